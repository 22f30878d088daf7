cmake_minimum_required(VERSION 3.25)
project(granmix VERSION 0.1.0 DESCRIPTION "Shear-induced diffusion in dense granular flows: DEM, closure, continuum"
        LANGUAGES C CXX)

# Release by default: everything timed is built this way.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRANMIX_NATIVE "Tune for the build machine (-march=native)" ON)
option(GRANMIX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRANMIX_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(GRANMIX_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANMIX_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments everything)" OFF)
# The Python package (python/); not with the sanitizers, whose runtime must come first in the process.
option(GRANMIX_BUILD_PYTHON "Build the granmix Python package (pybind11)" ON)

add_compile_options(-Wall -Wextra)
# granmix never reads errno after a maths call nor traps on floating-point exceptions. Without these
# GCC guards every sqrt with a branch to the errno-setting library call and will not vectorise floor(),
# which keeps the pair loop and the integrator from vectorising. Neither changes a computed value.
add_compile_options(-fno-math-errno -fno-trapping-math)
if(GRANMIX_NATIVE AND NOT GRANMIX_SANITIZE)
  add_compile_options(-march=native)
endif()
if(GRANMIX_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRANMIX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if((GRANMIX_SANITIZE OR GRANMIX_FUZZ) AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # The sanitizers' checks keep clang from vectorising the `omp simd` loops, and it says so for each.
  add_compile_options(-Wno-pass-failed)
endif()

# --- dependencies (DESIGN.md §5) -------------------------------------------------------------
# PETSc links the OpenMPI flavour of HDF5; take the same one so a process holds one HDF5 copy.
set(HDF5_C_COMPILER_EXECUTABLE /usr/bin/h5pcc.openmpi CACHE FILEPATH "")
set(HDF5_CXX_COMPILER_EXECUTABLE /usr/bin/h5c++.openmpi CACHE FILEPATH "")
set(HDF5_PREFER_PARALLEL ON)
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode arkode nvecserial sunlinsolband sunmatrixband
             sunlinsolspgmr)

# One imported target for the HDF5 the whole project uses (C API, OpenMPI flavour).
add_library(granmix_hdf5 INTERFACE)
target_include_directories(granmix_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(granmix_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_compile_definitions(granmix_hdf5 INTERFACE ${HDF5_DEFINITIONS})

include(GNUInstallDirs)
set(GRANMIX_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/granmix)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/common/version.hpp @ONLY)

# granmix_add_library(<folder> <sources...>): one library per module, namespaced alias, headers
# installed under include/granmix/<folder>.
function(granmix_add_library name)
  add_library(granmix_${name} ${ARGN})
  add_library(granmix::${name} ALIAS granmix_${name})
  set_target_properties(granmix_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME granmix_${name})
  get_target_property(_type granmix_${name} TYPE)
  set(_scope PUBLIC)
  if(_type STREQUAL "INTERFACE_LIBRARY")
    set(_scope INTERFACE)
  endif()
  target_include_directories(granmix_${name} ${_scope}
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
    $<INSTALL_INTERFACE:${GRANMIX_INSTALL_INCLUDEDIR}>)
  install(TARGETS granmix_${name} EXPORT granmixTargets)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${name}/ DESTINATION ${GRANMIX_INSTALL_INCLUDEDIR}/${name}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()

# Where the Python package is assembled and installed; the CLI's figure scripts import it from there.
set(GRANMIX_PYTHON_BUILT OFF)
if(GRANMIX_BUILD_PYTHON AND NOT GRANMIX_SANITIZE AND NOT GRANMIX_FUZZ)
  set(GRANMIX_PYTHON_BUILT ON)
endif()
set(GRANMIX_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set(GRANMIX_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Folder, relative to the install prefix, that receives the granmix Python package")

add_subdirectory(common)
add_subdirectory(dem)
add_subdirectory(closure)
add_subdirectory(continuum)
add_subdirectory(compare)
add_subdirectory(apps)
if(GRANMIX_PYTHON_BUILT)
  add_subdirectory(python)
endif()
if(GRANMIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANMIX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GRANMIX_FUZZ)
  add_subdirectory(fuzz)
endif()

# --- install + exported package: find_package(granmix) -------------------------------------------
install(FILES ${PROJECT_BINARY_DIR}/generated/common/version.hpp DESTINATION ${GRANMIX_INSTALL_INCLUDEDIR}/common)
install(TARGETS granmix_hdf5 EXPORT granmixTargets)
install(EXPORT granmixTargets NAMESPACE granmix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/granmixConfig.cmake.in ${PROJECT_BINARY_DIR}/granmixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/granmixConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/granmixConfig.cmake ${PROJECT_BINARY_DIR}/granmixConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/granmix)
