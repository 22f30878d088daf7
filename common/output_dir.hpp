#pragma once
// Output files are written to a temporary name in the same folder and renamed into place, so a
// reader (or a resumed run) sees either the complete old file or the complete new one, never half.
#include <filesystem>
#include <functional>
#include <string>

namespace granmix::common {

// Calls write(temporary_path), then renames the temporary file onto `path` (atomic on POSIX).
// If write throws, the temporary file is removed and `path` is left as it was.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write);

// Same, for text content.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

// Reads a whole text file; throws std::invalid_argument for a directory and std::runtime_error naming
// the file if it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

// Prepares an output directory before a run writes into it. Throws std::invalid_argument when `dir`
// is a file, or already holds a finished result (`marker` exists) and `force` is false.
void prepare_output_dir(const std::filesystem::path& dir, const std::string& marker, bool force);

}  // namespace granmix::common
