granmix_add_test(test_common LIBS granmix::common GTest::gtest_main SOURCES test_statistics.cpp test_hdf5_file.cpp test_mixing_growth.cpp test_mixing_comparison.cpp
  test_mixing.cpp)
# GCC 12 at -O3 warns inside libstdc++'s std::binomial_distribution (random.tcc) about variables it
# does initialise: a known false positive, not in granmix code.
set_source_files_properties(test_mixing_growth.cpp test_mixing_comparison.cpp PROPERTIES COMPILE_OPTIONS
                            -Wno-maybe-uninitialized)
