# Example 04 — someone else's solver embedding granmix's closure D(I, C): a stand-alone CMake project
# that only needs `find_package(granmix)`.
cmake_minimum_required(VERSION 3.25)
project(my_segregation_solver LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
if(NOT TARGET granmix::closure)
  find_package(granmix REQUIRED)
endif()
add_executable(04_embed_closure main.cpp)
target_link_libraries(04_embed_closure PRIVATE granmix::closure)
