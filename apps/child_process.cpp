#include "apps/child_process.hpp"

#include <fmt/core.h>

#include <cstdlib>
#include <stdexcept>

namespace granmix::apps {

namespace fs = std::filesystem;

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
         std::system(fmt::format("{} -c 'import matplotlib, h5py' >/dev/null 2>&1", figure_python).c_str()) ==
             0;
}

namespace {
// A usable package folder: the pure-Python part and the compiled module (configure copies the former
// even when the module is not built yet).
bool holds_package(const fs::path& dir) {
  if (!fs::exists(dir / "granmix" / "__init__.py")) return false;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir / "granmix", ec))
    if (entry.path().filename().string().rfind("_granmix", 0) == 0 && entry.path().extension() == ".so")
      return true;
  return false;
}
}  // namespace

fs::path python_package_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / GRANMIX_PYTHON_INSTALL_DIR;
    if (holds_package(installed)) return installed;
  }
#ifdef GRANMIX_PYTHON_BUILD_DIR
  if (holds_package(GRANMIX_PYTHON_BUILD_DIR)) return GRANMIX_PYTHON_BUILD_DIR;
#endif
  return {};
}

namespace {
int run_python(const std::vector<std::string>& argv, const fs::path& log) {
  const fs::path package = python_package_dir();
  if (package.empty())
    throw std::runtime_error(
        "the granmix Python package is not built (ninja -C build granmix_python; configure with "
        "GRANMIX_BUILD_PYTHON=ON)");
  std::string path = package.string();
  if (const char* existing = std::getenv("PYTHONPATH"); existing && *existing)
    path += std::string(":") + existing;
  return run_child(figure_python, argv, log, {"PYTHONPATH=" + path});
}
}  // namespace

int run_python_script(const fs::path& script, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv{script.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_python(argv, log);
}

int run_python_module(const std::string& module, const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv{"-m", module};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_python(argv, log);
}

}  // namespace granmix::apps
