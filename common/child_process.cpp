#include "common/child_process.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <stdexcept>

#include "common/exit_codes.hpp"

extern char** environ;

namespace granmix::common {

namespace fs = std::filesystem;

namespace {
int decoded(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}
}  // namespace

pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& environment) {
  auto replaced = [&](const std::string& entry) {
    for (const auto& e : environment)
      if (entry.compare(0, e.find('=') + 1, e, 0, e.find('=') + 1) == 0) return true;
    return false;
  };
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (entry.rfind("OMPI_", 0) == 0 || entry.rfind("PMIX_", 0) == 0 || entry.rfind("PMI_", 0) == 0) continue;
    if (replaced(entry)) continue;
    env_strings.push_back(entry);
  }
  env_strings.insert(env_strings.end(), environment.begin(), environment.end());
  std::vector<char*> argv{const_cast<char*>(exe.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + exe + " (log " + log.string() + ")");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    ::execve(exe.c_str(), argv.data(), envp.data());
    ::_exit(exit_not_started);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  return decoded(status);
}

ChildExit wait_for_any() {
  int status = 0;
  pid_t pid;
  while ((pid = ::waitpid(-1, &status, 0)) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed while waiting for child processes");
  }
  return {pid, decoded(status)};
}

int run_child(const std::string& exe, const std::vector<std::string>& args, const fs::path& log,
              const std::vector<std::string>& environment) {
  return wait_for(spawn(exe, args, log, environment));
}

std::string exit_meaning(int code) {
  switch (code) {
    case exit_success:
      return "ok";
    case exit_bad_input:
      return "bad input";
    case exit_breakdown:
      return "physical breakdown";
    case exit_not_started:
      return "could not start the executable";
    default:
      return "error";
  }
}

std::string last_line_of(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace granmix::common
