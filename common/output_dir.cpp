#include "common/output_dir.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granmix::common {

namespace fs = std::filesystem;

void write_file_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  fs::path temporary = path;
  temporary += ".tmp." + std::to_string(::getpid());
  try {
    write(temporary);
    fs::rename(temporary, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void write_text_atomically(const fs::path& path, const std::string& content) {
  write_file_atomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + temporary.string());
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("write failed for " + temporary.string());
  });
}

std::string read_text_file(const fs::path& path) {
  // A directory opens as an empty stream on Linux; say what it is instead of parsing nothing.
  if (fs::is_directory(path)) throw std::invalid_argument(path.string() + " is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

void prepare_output_dir(const fs::path& dir, const std::string& marker, bool force) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::invalid_argument("--out: '" + dir.string() + "' exists and is not a directory");
  if (fs::exists(dir / marker) && !force)
    throw std::invalid_argument("--out: '" + dir.string() + "' already holds a finished result (" + marker +
                                "); use --force to overwrite or --resume to continue");
}

}  // namespace granmix::common
