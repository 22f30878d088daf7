#pragma once
// Internal: constructors of the integrator back ends, called by make_time_integrator.
#include <memory>

#include "continuum/time_integrator.hpp"

namespace granmix::continuum::detail {

// The linear solver of the implicit stages, by problem size (measured, docs/verification-continuum.md
// #speed): direct LU where it is exact and cheap, the 1D problem (a tridiagonal band: O(n)) and small 2D
// grids; GMRES preconditioned by ILU(0) (block Jacobi + ILU(0) across ranks) above, where LU's fill-in
// grows as n^1.5 (128², LU 20.2 s against 1.4 s). The Krylov tolerance keeps mass to round-off: the
// operator conserves mass exactly, so a stage's mass error is the sum of its linear residual, below
// krylov_absolute_tolerance + krylov_relative_tolerance × |rhs| (measured drift <= 1e-15).
enum class LinearSolver { direct_lu, gmres_ilu };
inline constexpr long direct_solver_max_cells =
    512;  // LU and GMRES tie at 16x16, GMRES is 3x faster at 32x32
inline constexpr double krylov_relative_tolerance = 1e-12;
inline constexpr double krylov_absolute_tolerance = 1e-14;
inline LinearSolver default_linear_solver(const CellGrid& grid) {
  return grid.nx == 1 || grid.cells() <= direct_solver_max_cells ? LinearSolver::direct_lu
                                                                 : LinearSolver::gmres_ilu;
}

std::unique_ptr<TimeIntegrator> make_petsc_integrator(const TransportProblem& problem,
                                                      const IntegratorSettings& settings,
                                                      std::span<const double> initial_field,
                                                      MPI_Comm communicator);
std::unique_ptr<TimeIntegrator> make_sundials_integrator(const TransportProblem& problem,
                                                         const IntegratorSettings& settings,
                                                         std::span<const double> initial_field);

}  // namespace granmix::continuum::detail
