# Continuum model speed (issue 12): the 1D demo run and 2D grids per integrator, and the mixing-width
# fit that every record calls. Numbers quoted in docs/verification-continuum.md#speed.
add_executable(bench_continuum bench_continuum.cpp)
target_include_directories(bench_continuum PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_continuum PRIVATE granmix::continuum granmix::dem granmix::common benchmark::benchmark)
