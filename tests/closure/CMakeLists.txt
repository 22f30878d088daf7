# Closure tests: fits on synthetic sweeps, the calibrated law, closure.json.
granmix_add_test(test_closure LIBS granmix::closure nlohmann_json::nlohmann_json SOURCES test_fits.cpp test_calibrated_law.cpp)
target_link_libraries(test_closure PRIVATE GTest::gtest_main)

# The calibrate sweep, end to end through the granmix executable with a millisecond stand-in for
# `granmix shear` (also under mpirun with 2 ranks).
add_executable(fake_shear fake_shear.cpp)
target_link_libraries(fake_shear PRIVATE nlohmann_json::nlohmann_json)
target_include_directories(fake_shear PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
granmix_add_test(test_calibrate_sweep LIBS nlohmann_json::nlohmann_json SOURCES test_calibrate_sweep.cpp)
target_link_libraries(test_calibrate_sweep PRIVATE GTest::gtest_main)
target_compile_definitions(test_calibrate_sweep PRIVATE GRANMIX_EXECUTABLE="$<TARGET_FILE:granmix>"
                           FAKE_SHEAR_EXECUTABLE="$<TARGET_FILE:fake_shear>")
add_dependencies(test_calibrate_sweep granmix fake_shear)

# The same sweep as a library call (closure/sweep.hpp), as a C++ program would run it.
granmix_add_test(test_sweep LIBS granmix::closure SOURCES test_sweep.cpp)
target_link_libraries(test_sweep PRIVATE GTest::gtest_main)
target_compile_definitions(test_sweep PRIVATE FAKE_SHEAR_EXECUTABLE="$<TARGET_FILE:fake_shear>")
add_dependencies(test_sweep fake_shear)
