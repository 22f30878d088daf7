#pragma once
// Running programs as child processes (the calibration sweep's `granmix shear` cases, predict's DEM and
// continuum sides, the figure scripts). A child is a plain serial run: MPI launcher variables
// (OMPI_*, PMIX_*, PMI_*) are removed from its environment, so a child of an mpirun rank does not try
// to join that rank's MPI job. POSIX (fork + execve).
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace granmix::common {

// Starts `exe args...` with stdout and stderr appended to `log`; returns the child's pid. `environment`:
// NAME=VALUE entries set in the child (replacing NAME if this process has it).
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& log,
            const std::vector<std::string>& environment = {});

// Waits for `pid`; returns its exit code (128 + signal if it was killed).
int wait_for(pid_t pid);

// Waits for any child; returns its pid and exit code (as wait_for).
struct ChildExit {
  pid_t pid = 0;
  int exit_code = 0;
};
ChildExit wait_for_any();

// spawn + wait_for.
int run_child(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& log,
              const std::vector<std::string>& environment = {});

// A few words for an exit code of a granmix child (common/exit_codes.hpp).
std::string exit_meaning(int code);

// Last non-empty line of a text file ("" if none): the child's last word, for failure messages.
std::string last_line_of(const std::filesystem::path& path);

}  // namespace granmix::common
