# granmix CLI: one source file per subcommand (cmd_<sub>.cpp), registered in main.cpp.
add_executable(granmix main.cpp cmd_shear.cpp)
target_include_directories(granmix PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(granmix PRIVATE granmix::dem granmix::closure granmix::continuum CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json)
# CLI11 is a heavy header: compile it once for all subcommand files.
target_precompile_headers(granmix PRIVATE <CLI/CLI.hpp>)
install(TARGETS granmix)
