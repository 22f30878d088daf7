// 2 MPI ranks agree with one: the PETSc back end decomposes the rows over PETSC_COMM_WORLD; every rank
// also solves the whole problem alone (PETSC_COMM_SELF) and compares. Run under mpirun -n 2 (or more; the
// test refuses one rank, where it would compare a run with itself).
#include <gtest/gtest.h>

#include <algorithm>

#include "continuum/petsc_session.hpp"
#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using namespace testing;

// Same residual arithmetic on every cell; only the LU (PETSc native vs MUMPS) and the norm reductions
// differ in round-off, which the adaptive step control carries through a few hundred steps: 1e-12.
constexpr double rank_agreement_tolerance = 1e-12;

// fixed_step > 0: the 2D sheared problem has a nonlinear implicit part (limited remap), whose Newton
// iteration counts differ between LU back ends in the last bit; under error control that changes the
// step sequence and the answers then differ at the tolerance level (1.8e-6 at rtol 1e-7, observed).
// Fixed steps compare the discretisation itself.
void expect_ranks_agree(const TransportProblem& problem, std::span<const double> initial, double end_time,
                        double fixed_step = 0.0, double tolerance = rank_agreement_tolerance) {
  ASSERT_GT(PetscSession::size(), 1) << "run under mpirun -n 2 or more: one rank compares a run with itself";
  auto settings = tight(IntegratorKind::petsc, 1e-7, 1e-9);
  settings.fixed_step = fixed_step;
  const auto distributed = run(problem, settings, initial, end_time, MPI_COMM_WORLD);
  const auto alone = run(problem, settings, initial, end_time, MPI_COMM_SELF);
  const double difference = max_difference(distributed.field, alone.field);
  if (PetscSession::rank() == 0)
    std::printf("[mpi %d ranks vs 1] max difference %.3e (steps %ld vs %ld; max c %.6f vs %.6f)\n",
                PetscSession::size(), difference, distributed.statistics.steps, alone.statistics.steps,
                *std::max_element(distributed.field.begin(), distributed.field.end()),
                *std::max_element(alone.field.begin(), alone.field.end()));
  EXPECT_LE(difference, tolerance);
}

TEST(MpiDecomposition, TwoDimensionalShearedDiscAgrees) {
  const CellGrid grid{16, 24, 1.0, 1.0};
  auto problem = TransportProblem::uniform(grid, 1.0, 2e-3);
  // Upwind: the implicit part is linear (one exact solve per stage), so fixed steps make both runs do
  // the same arithmetic up to the LU back end. The limited schemes' Newton path is covered by the
  // adaptive comparison reported in docs/verification-continuum.md.
  problem.reconstruction = Reconstruction::upwind;
  expect_ranks_agree(problem, red_disc(grid, 0.4, 0.05, 0.25), 0.5, 0.01);
}

// Above 512 cells the stages are solved by GMRES (ILU(0) alone, block Jacobi + ILU(0) across ranks) to a
// relative residual of 1e-12: the preconditioners differ, so the solutions agree to the Krylov tolerance
// carried through 50 fixed steps, not to round-off (measured 6.0e-13 on 2 ranks): 1e-11.
constexpr double krylov_rank_agreement_tolerance = 1e-11;
TEST(MpiDecomposition, TwoDimensionalKrylovSolveAgrees) {
  const CellGrid grid{24, 36, 1.0, 1.0};  // 864 cells: GMRES + ILU(0)
  auto problem = TransportProblem::uniform(grid, 1.0, 2e-3);
  problem.reconstruction = Reconstruction::upwind;
  expect_ranks_agree(problem, red_disc(grid, 0.4, 0.05, 0.25), 0.5, 0.01, krylov_rank_agreement_tolerance);
}

TEST(MpiDecomposition, OneDimensionalStepAgrees) {
  const CellGrid grid{1, 128, 1.0, 1.0};
  auto problem = TransportProblem::uniform(grid, 0.1, 0.01);
  expect_ranks_agree(problem, red_lower_half(grid), 2.0);
}

}  // namespace
}  // namespace granmix::continuum
