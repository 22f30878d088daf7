#include "common/hdf5_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace granmix::common {

namespace {

// Owns one HDF5 identifier and closes it with the matching function.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// Chunks of at most this many values (8 MB of doubles), well below HDF5's 4 GB chunk limit.
constexpr hsize_t max_chunk_values = hsize_t{1} << 20;

// Writing that fails is a failure of the machine (disk full, permissions): std::runtime_error, exit 1.
[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error("HDF5 file " + path.string() + ": " + what);
}

hid_t check(hid_t id, const std::filesystem::path& path, const std::string& what) {
  if (id < 0) fail(path, what);
  return id;
}

// A file that cannot be read as granmix wrote it (damaged, truncated, or not granmix's) is bad input,
// like malformed JSON: std::invalid_argument, exit 2, wherever it is read (resume, compare, Python).
[[noreturn]] void fail_reading(const std::filesystem::path& path, const std::string& what) {
  throw std::invalid_argument("HDF5 file " + path.string() + ": " + what);
}

hid_t check_reading(hid_t id, const std::filesystem::path& path, const std::string& what) {
  if (id < 0) fail_reading(path, what);
  return id;
}

void write_dataset(hid_t file, const std::filesystem::path& path, const std::string& name, hid_t type,
                   const void* data, std::span<const hsize_t> dims) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), path,
                     "dataspace for " + name),
               H5Sclose);
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(file, name.c_str(), H5P_DEFAULT);
  bool empty = false;
  for (hsize_t d : dims) empty = empty || d == 0;
  // Every non-empty dataset is chunked with a Fletcher-32 checksum, so a damaged file (a bit flip, a
  // truncated chunk) fails to read with an error instead of handing back garbage.
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!empty) {
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    hsize_t row_values = 1;
    for (std::size_t k = 1; k < chunk.size(); ++k) row_values *= chunk[k];
    chunk[0] = std::max<hsize_t>(
        1, std::min<hsize_t>(chunk[0], max_chunk_values / std::max<hsize_t>(row_values, 1)));
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_fletcher32(dcpl.get());
  }
  Handle set(check(H5Dcreate2(file, name.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                   path, "cannot create dataset " + name),
             H5Dclose);
  if (!empty && H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, "cannot write dataset " + name);
}

template <typename T>
std::vector<T> read_dataset(hid_t file, const std::filesystem::path& path, const std::string& name,
                            hid_t type) {
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) fail_reading(path, "no dataset " + name);
  Handle set(check_reading(H5Dopen2(file, name.c_str(), H5P_DEFAULT), path, "cannot open dataset " + name),
             H5Dclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) fail_reading(path, "bad dataspace for " + name);
  std::vector<T> values(static_cast<std::size_t>(count));
  if (count > 0 && H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    fail_reading(path, "cannot read dataset " + name);
  return values;
}

Handle open_object(hid_t file, const std::filesystem::path& path, const std::string& object, bool reading) {
  const hid_t id = H5Oopen(file, object.c_str(), H5P_DEFAULT);
  return Handle(
      reading ? check_reading(id, path, "no object " + object) : check(id, path, "no object " + object),
      H5Oclose);
}

void write_attribute(hid_t file, const std::filesystem::path& path, const std::string& object,
                     const std::string& key, hid_t type, const void* data) {
  Handle target = open_object(file, path, object, false);
  if (H5Aexists(target.get(), key.c_str()) > 0) H5Adelete(target.get(), key.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(check(H5Acreate2(target.get(), key.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                         path, "cannot create attribute " + key),
                   H5Aclose);
  if (H5Awrite(attribute.get(), type, data) < 0) fail(path, "cannot write attribute " + key);
}

template <typename T>
T read_attribute(hid_t file, const std::filesystem::path& path, const std::string& object,
                 const std::string& key, hid_t type) {
  Handle target = open_object(file, path, object, true);
  if (H5Aexists(target.get(), key.c_str()) <= 0) fail_reading(path, "no attribute " + key + " on " + object);
  Handle attribute(
      check_reading(H5Aopen(target.get(), key.c_str(), H5P_DEFAULT), path, "cannot open attribute " + key),
      H5Aclose);
  T value{};
  if (H5Aread(attribute.get(), type, &value) < 0) fail_reading(path, "cannot read attribute " + key);
  return value;
}

}  // namespace

Hdf5File::Hdf5File(const std::filesystem::path& path, Mode mode) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // we report errors ourselves, in one line
  if (mode == Mode::create_truncate) {
    // The 1.8+ file format checksums its metadata, so damaged headers are detected on open/read.
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    file_id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
    if (file_id_ < 0) fail(path, "cannot create");
  } else {
    if (!std::filesystem::is_regular_file(path)) fail_reading(path, "does not exist or is not a file");
    file_id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file_id_ < 0) fail_reading(path, "cannot open (not an HDF5 file, or damaged)");
  }
}

Hdf5File::~Hdf5File() {
  if (file_id_ >= 0) H5Fclose(file_id_);
}

void Hdf5File::write(const std::string& name, std::span<const double> values) {
  const hsize_t dims[1] = {values.size()};
  write_dataset(file_id_, path_, name, H5T_NATIVE_DOUBLE, values.data(), dims);
}

void Hdf5File::write(const std::string& name, std::span<const std::int64_t> values) {
  const hsize_t dims[1] = {values.size()};
  write_dataset(file_id_, path_, name, H5T_NATIVE_INT64, values.data(), dims);
}

void Hdf5File::write_2d(const std::string& name, std::span<const double> row_major, std::size_t rows,
                        std::size_t cols) {
  if (row_major.size() != rows * cols) throw std::invalid_argument("write_2d: size mismatch for " + name);
  const hsize_t dims[2] = {rows, cols};
  write_dataset(file_id_, path_, name, H5T_NATIVE_DOUBLE, row_major.data(), dims);
}

std::vector<double> Hdf5File::read_doubles(const std::string& name) const {
  return read_dataset<double>(file_id_, path_, name, H5T_NATIVE_DOUBLE);
}

std::vector<std::int64_t> Hdf5File::read_int64(const std::string& name) const {
  return read_dataset<std::int64_t>(file_id_, path_, name, H5T_NATIVE_INT64);
}

bool Hdf5File::exists(const std::string& name) const {
  // H5Lexists needs every intermediate link to exist; walk the path.
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    if (H5Lexists(file_id_, name.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return H5Lexists(file_id_, name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::size_t> Hdf5File::shape(const std::string& name) const {
  if (!exists(name)) return {};
  Handle set(check_reading(H5Dopen2(file_id_, name.c_str(), H5P_DEFAULT), path_, "cannot open " + name),
             H5Dclose);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank > 0 ? rank : 0));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

void Hdf5File::set_attribute(const std::string& object, const std::string& key, double value) {
  write_attribute(file_id_, path_, object, key, H5T_NATIVE_DOUBLE, &value);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& key, std::int64_t value) {
  write_attribute(file_id_, path_, object, key, H5T_NATIVE_INT64, &value);
}

// Strings are variable-length UTF-8, so h5py reads them as str (a fixed-length string comes back as
// bytes, and a report would show b'...').
void Hdf5File::set_attribute(const std::string& object, const std::string& key, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* text = value.c_str();
  write_attribute(file_id_, path_, object, key, type.get(), &text);
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& key) const {
  Handle target = open_object(file_id_, path_, object, true);
  const htri_t exists = H5Aexists(target.get(), key.c_str());
  if (exists < 0) fail_reading(path_, "cannot query attribute " + key + " on " + object);
  return exists > 0;
}

double Hdf5File::read_double_attribute(const std::string& object, const std::string& key) const {
  return read_attribute<double>(file_id_, path_, object, key, H5T_NATIVE_DOUBLE);
}

std::int64_t Hdf5File::read_int64_attribute(const std::string& object, const std::string& key) const {
  return read_attribute<std::int64_t>(file_id_, path_, object, key, H5T_NATIVE_INT64);
}

std::string Hdf5File::read_string_attribute(const std::string& object, const std::string& key) const {
  Handle target = open_object(file_id_, path_, object, true);
  if (H5Aexists(target.get(), key.c_str()) <= 0) fail_reading(path_, "no attribute " + key + " on " + object);
  Handle attribute(H5Aopen(target.get(), key.c_str(), H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    char* text = nullptr;
    if (H5Aread(attribute.get(), memory.get(), &text) < 0 || text == nullptr)
      fail_reading(path_, "cannot read attribute " + key);
    std::string value(text);
    H5free_memory(text);
    return value;
  }
  // Fixed-length strings, as files written before 2026-12-17 hold them.
  const std::size_t size = H5Tget_size(type.get());
  std::string value(size, '\0');
  if (H5Aread(attribute.get(), type.get(), value.data()) < 0)
    fail_reading(path_, "cannot read attribute " + key);
  value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
  return value;
}

}  // namespace granmix::common
