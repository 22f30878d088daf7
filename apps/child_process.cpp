#include "apps/child_process.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "apps/commands.hpp"

extern char** environ;

namespace granmix::apps {

namespace fs = std::filesystem;

pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (entry.rfind("OMPI_", 0) == 0 || entry.rfind("PMIX_", 0) == 0 || entry.rfind("PMI_", 0) == 0) continue;
    env_strings.push_back(entry);
  }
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
    ::_exit(127);  // exec failed
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

int run_child(const std::string& exe, const std::vector<std::string>& args, const fs::path& log) {
  return wait_for(spawn(exe, args, log));
}

std::string exit_meaning(int code) {
  switch (code) {
    case exit_success: return "ok";
    case exit_bad_input: return "bad input";
    case exit_breakdown: return "physical breakdown";
    case 127: return "could not start the executable";
    default: return "error";
  }
}

fs::path self_executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot locate the granmix executable (/proc/self/exe)");
  return exe;
}

fs::path shipped_file(const std::string& name, const fs::path& source_path) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "granmix" / name;
    if (fs::exists(installed)) return installed;
  }
  return source_path;
}

bool figure_python_available() {
  return fs::exists(figure_python) &&
         std::system(fmt::format("{} -c 'import matplotlib, h5py' >/dev/null 2>&1", figure_python).c_str()) == 0;
}

std::string last_line_of(const fs::path& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

}  // namespace granmix::apps
