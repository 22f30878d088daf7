#pragma once
// Each `granmix <sub>` lives in its own cmd_<sub>.cpp and registers itself here. Exit codes, shared by
// every subcommand: 0 success, 2 bad input (one line naming parameter, value, valid range; nothing
// written), 3 physical breakdown of a simulation, 1 anything else.
#include <functional>
#include <memory>
#include <string>

#include "common/exit_codes.hpp"

namespace CLI {
class App;
}
namespace granmix::closure {
class DiffusivityLaw;
}

namespace granmix::apps {

using common::exit_bad_input;  // common/exit_codes.hpp
using common::exit_breakdown;
using common::exit_failure;
using common::exit_success;

// A registered subcommand: its CLI11 node and the action that runs it after parsing.
struct Subcommand {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

// The law of `--closure FILE --closure-law LAW` (closure/closure_file.hpp), with a bad file reported as
// `--closure: FILE: what is wrong` (std::invalid_argument, exit 2); the same for every command.
std::unique_ptr<closure::DiffusivityLaw> load_closure_option(const std::string& file, const std::string& law);

Subcommand add_shear_command(CLI::App& parent);
Subcommand add_calibrate_command(CLI::App& parent);
Subcommand add_closure_command(CLI::App& parent);
Subcommand add_mix_command(CLI::App& parent);
Subcommand add_compare_command(CLI::App& parent);
Subcommand add_predict_command(CLI::App& parent);
Subcommand add_demo_command(CLI::App& parent);

}  // namespace granmix::apps
