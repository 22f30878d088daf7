# Google Benchmark programs. Speed targets are checked here, never in unit tests.
find_package(benchmark REQUIRED)
add_executable(bench_dem bench_dem.cpp)
target_include_directories(bench_dem PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_dem PRIVATE granmix::dem benchmark::benchmark)
add_subdirectory(continuum)
