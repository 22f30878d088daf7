# Continuum verification suite (DESIGN.md §3). PETSc needs its own main (test_main.cpp).
granmix_add_test(test_continuum LIBS granmix::continuum granmix::closure
  SOURCES test_main.cpp test_remap.cpp test_exact_solutions.cpp test_manufactured.cpp test_conservation.cpp test_diffusivity_law.cpp
          test_variable_flow.cpp)

# 2 MPI ranks against one rank alone (as root OpenMPI needs the two ALLOW_RUN_AS_ROOT variables). One
# rank would compare a run with itself; 3 ranks oversubscribe the 2-core CI machine (busy-polling MPI:
# 284 s instead of 1.3 s).
add_executable(test_continuum_mpi test_main.cpp test_mpi_decomposition.cpp)
set_property(GLOBAL APPEND PROPERTY GRANMIX_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi_decomposition.cpp)
target_include_directories(test_continuum_mpi PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(test_continuum_mpi PRIVATE granmix::continuum GTest::gtest)
foreach(ranks 2)
  add_test(NAME continuum_mpi_${ranks}_ranks
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:test_continuum_mpi>)
  set_tests_properties(continuum_mpi_${ranks}_ranks PROPERTIES TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
