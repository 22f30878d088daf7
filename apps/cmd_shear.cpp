#include <CLI/CLI.hpp>
#include <stdexcept>

#include "apps/commands.hpp"

namespace granmix::apps {
Subcommand add_shear_command(CLI::App& parent) {
  auto* app = parent.add_subcommand("shear", "Lees–Edwards plane-shear DEM run (in development)");
  return {app, [] () -> int { throw std::runtime_error("granmix shear is being written"); }};
}
}  // namespace granmix::apps
