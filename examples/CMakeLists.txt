# granmix examples: small programs against the *installed* library (find_package(granmix)), built as
# an outside project exactly as a user would:
#   cmake --install build --prefix /tmp/granmix-install
#   cmake -S examples -B build-examples -G Ninja -DCMAKE_PREFIX_PATH=/tmp/granmix-install
#   ninja -C build-examples
cmake_minimum_required(VERSION 3.25)
project(granmix_examples LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(granmix REQUIRED)

add_executable(01_calibrate_closure 01_calibrate_closure/main.cpp)
target_link_libraries(01_calibrate_closure PRIVATE granmix::dem granmix::closure)

add_executable(02_continuum_mixing 02_continuum_mixing/main.cpp)
target_link_libraries(02_continuum_mixing PRIVATE granmix::continuum granmix::closure granmix::dem)

add_executable(03_compare_with_dem 03_compare_with_dem/main.cpp)
target_link_libraries(03_compare_with_dem PRIVATE granmix::compare)

# 04 is its own outside project (examples/04_embed_closure/CMakeLists.txt); built here too.
add_subdirectory(04_embed_closure)
