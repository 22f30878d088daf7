# GoogleTest suite. Tests are small (a few hundred grains, short strains) and assert physics with
# named, justified tolerances. Each module's tests live in their own folder and executable.
find_package(GTest REQUIRED)
include(GoogleTest)

# granmix_add_test(<name> LIBS <targets...> SOURCES <files...>)
function(granmix_add_test name)
  cmake_parse_arguments(T "" "" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(common)
add_subdirectory(dem)
add_subdirectory(cli)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/closure/CMakeLists.txt)
  add_subdirectory(robustness)  # needs fake_shear from tests/closure
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/continuum/CMakeLists.txt)
  add_subdirectory(continuum)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/closure/CMakeLists.txt)
  add_subdirectory(closure)
endif()
if(TARGET granmix_python)
  add_subdirectory(python)
endif()
