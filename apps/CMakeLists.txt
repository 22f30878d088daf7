# granmix CLI: one source file per subcommand (cmd_<sub>.cpp), registered in main.cpp.
add_executable(granmix main.cpp child_process.cpp cmd_shear.cpp cmd_calibrate.cpp cmd_closure.cpp cmd_mix.cpp cmd_compare.cpp)
target_include_directories(granmix PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(granmix PRIVATE granmix::dem granmix::closure granmix::continuum granmix::compare CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json MPI::MPI_CXX)
# CLI11 is a heavy header: compile it once for all subcommand files.
target_precompile_headers(granmix PRIVATE <CLI/CLI.hpp>)
# granmix calibrate draws Figures 2–4 with this script (installed beside the binary's share/ folder).
target_compile_definitions(granmix PRIVATE GRANMIX_SOURCE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_calibration.py")
target_compile_definitions(granmix PRIVATE GRANMIX_SOURCE_COMPARE_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/compare_report.py"
                                           GRANMIX_SOURCE_REFERENCE_CLOSURE="${PROJECT_SOURCE_DIR}/data/closure_reference.json")
# The figure scripts import the granmix Python package: installed beside the binary, else the build tree's.
if(GRANMIX_PYTHON_BUILT)
  target_compile_definitions(granmix PRIVATE GRANMIX_PYTHON_BUILD_DIR="${GRANMIX_PYTHON_BUILD_DIR}")
endif()
target_compile_definitions(granmix PRIVATE GRANMIX_PYTHON_INSTALL_DIR="${GRANMIX_PYTHON_INSTALL_DIR}")
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_calibration.py ${PROJECT_SOURCE_DIR}/scripts/compare_report.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/granmix)
install(FILES ${PROJECT_SOURCE_DIR}/data/closure_reference.json DESTINATION ${CMAKE_INSTALL_DATADIR}/granmix OPTIONAL)
install(TARGETS granmix)
