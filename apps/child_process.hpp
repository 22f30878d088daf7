#pragma once
// What the commands need to run their helper scripts and sibling commands: this executable, the
// shipped files beside it and the figure Python (the process plumbing itself: common/child_process).
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/child_process.hpp"

namespace granmix::apps {

// spawn, wait_for, run_child, exit_meaning, last_line_of: common/child_process.hpp.
using common::exit_meaning;
using common::last_line_of;
using common::run_child;
using common::spawn;
using common::wait_for;

// This executable (/proc/self/exe).
std::filesystem::path self_executable();

// A file shipped with granmix: the installed share/granmix/<name> next to the executable if there,
// else the source tree's `source_path`.
std::filesystem::path shipped_file(const std::string& name, const std::filesystem::path& source_path);

// The python used for figures: Debian's, which has the packaged matplotlib (DESIGN.md §5).
inline constexpr const char* figure_python = "/usr/bin/python3";
// True if figure_python exists and imports matplotlib and h5py.
bool figure_python_available();

// The folder holding the granmix Python package (granmix/__init__.py and its compiled _granmix module):
// the installed <prefix>/lib/python3/dist-packages beside this executable, else the build tree's; empty
// when the package is not built (GRANMIX_BUILD_PYTHON=OFF, or its target not built yet).
std::filesystem::path python_package_dir();

// Runs `figure_python script args...` with the package folder first on PYTHONPATH (the figure scripts
// take the paper's law and the run readers from the package); output appended to `log`. Returns the exit
// code, or throws std::runtime_error saying the package is missing.
int run_python_script(const std::filesystem::path& script, const std::vector<std::string>& args,
                      const std::filesystem::path& log);
// The same for `figure_python -m module args...` (a module of the package, e.g. granmix.heterogeneous).
int run_python_module(const std::string& module, const std::vector<std::string>& args,
                      const std::filesystem::path& log);

}  // namespace granmix::apps
