# Closure tests: fits on synthetic sweeps, the calibrated law, closure.json.
granmix_add_test(test_closure LIBS granmix::closure SOURCES test_fits.cpp test_calibrated_law.cpp)
target_link_libraries(test_closure PRIVATE GTest::gtest_main)
