# The granmix Python package (issue 13): a compiled module `granmix._granmix` (pybind11 from Debian)
# plus the pure-Python part in granmix/. The build assembles the importable package in
# build/python/granmix (PYTHONPATH=build/python); `cmake --install` puts it under
# <prefix>/${GRANMIX_PYTHON_INSTALL_DIR}/granmix. No second build system.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "Python the package is built for (Debian's, with numpy and h5py; another python3 may shadow it on PATH)")
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

# GRANMIX_PYTHON_BUILD_DIR and GRANMIX_PYTHON_INSTALL_DIR: top-level CMakeLists.txt (apps/ needs them too).

# NO_EXTRAS: no LTO or stripping (the linked granmix libraries are not LTO objects; a minute saved per
# link on 2 cores). Symbols of the static granmix libraries stay inside the module (--exclude-libs).
pybind11_add_module(granmix_python MODULE NO_EXTRAS module.cpp bind_closure.cpp bind_mixing.cpp closure_arrays.cpp)
# The closure's D on arrays is vectorised with glibc's vector pow (closure_arrays.cpp): -fopenmp-simd
# honours its `omp simd` loop without OpenMP threads; without libmvec the loop calls the scalar pow.
find_library(GRANMIX_LIBMVEC mvec)
set_source_files_properties(closure_arrays.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
if(GRANMIX_LIBMVEC)
  target_compile_definitions(granmix_python PRIVATE GRANMIX_HAVE_LIBMVEC)
  target_link_libraries(granmix_python PRIVATE ${GRANMIX_LIBMVEC})
endif()
target_include_directories(granmix_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(granmix_python PRIVATE granmix::continuum granmix::closure granmix::dem granmix::common fmt::fmt
                      nlohmann_json::nlohmann_json PkgConfig::PETSC MPI::MPI_CXX)
target_link_options(granmix_python PRIVATE -Wl,--exclude-libs,ALL)
set_target_properties(granmix_python PROPERTIES OUTPUT_NAME _granmix CXX_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${GRANMIX_PYTHON_BUILD_DIR}/granmix)

set(granmix_python_sources granmix/__init__.py granmix/mixing.py granmix/runs.py granmix/heterogeneous.py)
foreach(source ${granmix_python_sources})
  configure_file(${source} ${GRANMIX_PYTHON_BUILD_DIR}/${source} COPYONLY)  # re-copied when it changes
endforeach()

install(TARGETS granmix_python LIBRARY DESTINATION ${GRANMIX_PYTHON_INSTALL_DIR}/granmix)
list(TRANSFORM granmix_python_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
install(FILES ${granmix_python_sources} DESTINATION ${GRANMIX_PYTHON_INSTALL_DIR}/granmix)
