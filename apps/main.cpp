// granmix: command-line front end. Thin by design: parse, call the library, write output.
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <exception>
#include <stdexcept>
#include <vector>

#include "apps/commands.hpp"
#include "common/version.hpp"
#include "dem/breakdown.hpp"

int main(int argc, char** argv) {
  using namespace granmix::apps;
  CLI::App app{"granmix — shear-induced diffusion in dense granular flows: DEM shear cell, closure "
               "calibration, continuum mixing model"};
  app.set_version_flag("--version", std::string("granmix ") + granmix::version_string);
  app.require_subcommand(1);

  std::vector<Subcommand> commands;
  commands.push_back(add_shear_command(app));
  commands.push_back(add_calibrate_command(app));
  commands.push_back(add_closure_command(app));
  commands.push_back(add_mix_command(app));
  commands.push_back(add_compare_command(app));
  commands.push_back(add_predict_command(app));
  commands.push_back(add_demo_command(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "granmix: {}\n", e.what());
    return exit_bad_input;
  }
  for (const auto& command : commands) {
    if (!command.app->parsed()) continue;
    try {
      return command.run();
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "granmix {}: {}\n", command.app->get_name(), e.what());
      return exit_bad_input;
    } catch (const granmix::dem::PhysicalBreakdown& e) {
      fmt::print(stderr, "granmix {}: physical breakdown: {}\n", command.app->get_name(), e.what());
      return exit_breakdown;
    } catch (const std::exception& e) {
      fmt::print(stderr, "granmix {}: error: {}\n", command.app->get_name(), e.what());
      return exit_failure;
    }
  }
  return exit_failure;
}
