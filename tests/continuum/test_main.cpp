// gtest main for tests that use PETSc: PETSc (and MPI) are initialised once around the whole suite.
#include <gtest/gtest.h>

#include "continuum/petsc_session.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  granmix::continuum::PetscSession session(&argc, &argv);
  return RUN_ALL_TESTS();
}
