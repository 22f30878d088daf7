#pragma once
// A thin RAII layer over the HDF5 C API (OpenMPI flavour, the one PETSc links): files, groups,
// 1D/2D double and int64 datasets, scalar attributes. Errors throw std::runtime_error naming the
// file and the object; HDF5's own error stack printing is switched off.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace granmix::common {

class Hdf5File {
 public:
  enum class Mode { create_truncate, read_only };
  Hdf5File(const std::filesystem::path& path, Mode mode);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;

  // Datasets; intermediate groups in `name` ("a/b/c") are created as needed.
  void write(const std::string& name, std::span<const double> values);
  void write(const std::string& name, std::span<const std::int64_t> values);
  void write_2d(const std::string& name, std::span<const double> row_major, std::size_t rows,
                std::size_t cols);
  std::vector<double> read_doubles(const std::string& name) const;
  std::vector<std::int64_t> read_int64(const std::string& name) const;
  // Shape of a dataset (empty if the object does not exist).
  std::vector<std::size_t> shape(const std::string& name) const;
  bool exists(const std::string& name) const;

  // Attributes on an object ("/" for the file).
  void set_attribute(const std::string& object, const std::string& key, double value);
  void set_attribute(const std::string& object, const std::string& key, std::int64_t value);
  void set_attribute(const std::string& object, const std::string& key, const std::string& value);
  bool has_attribute(const std::string& object, const std::string& key) const;  // object must exist
  double read_double_attribute(const std::string& object, const std::string& key) const;
  std::int64_t read_int64_attribute(const std::string& object, const std::string& key) const;
  std::string read_string_attribute(const std::string& object, const std::string& key) const;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::int64_t file_id_ = -1;
};

}  // namespace granmix::common
