#include <gtest/gtest.h>

#include <filesystem>

#include "common/hdf5_file.hpp"
#include "common/output_dir.hpp"

using granmix::common::Hdf5File;

TEST(Hdf5File, RoundTripsDatasetsAndAttributes) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_roundtrip.h5";
  {
    Hdf5File file(path, Hdf5File::Mode::create_truncate);
    const std::vector<double> values{1.0, -2.5, 3.25};
    const std::vector<std::int64_t> ids{4, 5, 6};
    file.write("group/sub/values", values);
    file.write("ids", ids);
    file.write_2d("matrix", std::vector<double>{1, 2, 3, 4, 5, 6}, 2, 3);
    file.set_attribute("/", "name", std::string("granmix"));
    file.set_attribute("group", "pi", 3.5);
    file.set_attribute("/", "count", std::int64_t{42});
  }
  Hdf5File file(path, Hdf5File::Mode::read_only);
  EXPECT_EQ(file.read_doubles("group/sub/values"), (std::vector<double>{1.0, -2.5, 3.25}));
  EXPECT_EQ(file.read_int64("ids"), (std::vector<std::int64_t>{4, 5, 6}));
  EXPECT_EQ(file.shape("matrix"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(file.read_string_attribute("/", "name"), "granmix");
  EXPECT_EQ(file.read_double_attribute("group", "pi"), 3.5);
  EXPECT_EQ(file.read_int64_attribute("/", "count"), 42);
  EXPECT_FALSE(file.exists("missing/thing"));
  EXPECT_THROW(file.read_doubles("missing"), std::invalid_argument);
  std::filesystem::remove(path);
}

// A file that is not what granmix wrote is bad input (exit 2), not a machine failure.
TEST(Hdf5File, NonHdf5FileIsRefusedWithError) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_not_hdf5.h5";
  granmix::common::write_text_atomically(path, "this is not HDF5");
  EXPECT_THROW(Hdf5File(path, Hdf5File::Mode::read_only), std::invalid_argument);
  std::filesystem::remove(path);
}

TEST(OutputDir, FailedWriteLeavesOldFile) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_atomic.txt";
  granmix::common::write_text_atomically(path, "old");
  EXPECT_THROW(granmix::common::write_file_atomically(
                   path, [](const std::filesystem::path&) { throw std::runtime_error("disk full"); }),
               std::runtime_error);
  EXPECT_EQ(granmix::common::read_text_file(path), "old");
  std::filesystem::remove(path);
}
