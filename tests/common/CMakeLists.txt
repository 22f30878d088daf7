granmix_add_test(test_common LIBS granmix::common GTest::gtest_main SOURCES test_statistics.cpp test_hdf5_file.cpp test_mixing.cpp)
