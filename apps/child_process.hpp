#pragma once
// Running granmix subcommands and helper scripts as child processes (calibrate's cases, predict's
// DEM and continuum sides, the figure scripts). A child is a plain serial run: MPI launcher variables
// are removed from its environment.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace granmix::apps {

// Starts `exe args...` with stdout and stderr appended to `log`; returns the child's pid.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& log);

// Waits for `pid`; returns its exit code (128 + signal if it was killed).
int wait_for(pid_t pid);

// spawn + wait_for.
int run_child(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& log);

// One word for an exit code of a granmix child (0 ok, 2 bad input, 3 breakdown, 127 not started).
std::string exit_meaning(int code);

// This executable (/proc/self/exe).
std::filesystem::path self_executable();

// A file shipped with granmix: the installed share/granmix/<name> next to the executable if there,
// else the source tree's `source_path`.
std::filesystem::path shipped_file(const std::string& name, const std::filesystem::path& source_path);

// The python used for figures: Debian's, which has the packaged matplotlib (DESIGN.md §5).
inline constexpr const char* figure_python = "/usr/bin/python3";
// True if figure_python exists and imports matplotlib.
bool figure_python_available();

// Last non-empty line of a text file ("" if none).
std::string last_line_of(const std::filesystem::path& path);

}  // namespace granmix::apps
