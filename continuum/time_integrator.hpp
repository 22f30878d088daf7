#pragma once
// One interface over the time integrators of the continuum model. The integrator owns the state; every
// implementation calls the same TransportOperator for residuals and Jacobians (deal.II pattern: user
// code supplies residual and Jacobian, the integrator owns time and state). No PETSc or SUNDIALS
// headers here: they are confined to the implementation files.
#include <mpi.h>

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/enum_names.hpp"
#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

//  petsc:  PETSc TS; default ARKIMEX (advection explicit, diffusion implicit); any -ts_type from the
//          options database works (bdf, beuler, ... treat everything implicitly). MPI over y.
//  cvode:  SUNDIALS CVODE, BDF, everything implicit, Newton–GMRES with an exact-LU preconditioner.
//  arkode: SUNDIALS ARKODE ARKStep ImEx (advection explicit, diffusion implicit), same linear solver.
enum class IntegratorKind { petsc, cvode, arkode };
inline constexpr common::EnumName<IntegratorKind> integrator_kind_names[] = {
    {IntegratorKind::petsc, "petsc"}, {IntegratorKind::cvode, "cvode"}, {IntegratorKind::arkode, "arkode"}};
IntegratorKind parse_integrator_kind(const std::string& name);
std::string to_string(IntegratorKind kind);

struct IntegratorSettings {
  IntegratorKind kind = IntegratorKind::petsc;
  // Local error control, weights rtol |c| + atol. c is a fraction in [0, 1], so atol is absolute.
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-9;
  // > 0: fixed steps of this size [t_i] (no error control; for temporal-order studies). CVODE has no
  // fixed-step mode and refuses it.
  double fixed_step = 0.0;
  // First step [t_i]; 0 lets the integrator estimate it (PETSc starts from initial_step_fallback).
  double initial_step = 0.0;
  // Raised far above ARKODE's default of 500, which is too small for diffusion-dominated PDEs.
  long max_steps = 100'000'000;
  // PETSc TS type before the options database is applied (-ts_type overrides it).
  std::string petsc_ts_type = "arkimex";

  static constexpr double initial_step_fallback = 1e-4;  // [t_i], grown by the adaptor within a few steps
  void validate() const;
};

struct IntegratorStatistics {
  long steps = 0;            // accepted steps
  long rejected_steps = 0;   // steps rejected by error control or nonlinear-solver failure
  long rhs_evaluations = 0;  // TransportOperator evaluations (any term group; includes Jacobian-vector DQ)
  long jacobian_evaluations = 0;
  long nonlinear_iterations = 0;
  long linear_iterations = 0;
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  // Integrates from time() to `time` [t_i], landing on it exactly. Collective over the communicator.
  virtual void advance_to(double time) = 0;
  virtual double time() const = 0;
  // The whole field, row-major (j * nx + i), on every rank. Collective.
  virtual std::vector<double> gather_field() const = 0;
  virtual IntegratorStatistics statistics() const = 0;
  // e.g. "PETSc TS arkimex", "SUNDIALS CVODE BDF".
  virtual std::string description() const = 0;
};

// `initial_field` is the whole field (ny * nx values, row-major) on every rank. The petsc kind
// decomposes the rows of the grid over `communicator`; cvode and arkode run on one rank and refuse
// a communicator with more than one. PETSc must have been initialised (PetscSession) for every kind:
// the SUNDIALS preconditioner factorises with PETSc.
std::unique_ptr<TimeIntegrator> make_time_integrator(const TransportProblem& problem,
                                                     const IntegratorSettings& settings,
                                                     std::span<const double> initial_field,
                                                     MPI_Comm communicator);

// Total mass ∫c dA [d²] of a whole field.
double total_mass(const CellGrid& grid, std::span<const double> field);
// The conserved mass ∫φc dA [d²] (the area of tagged grains) with φ per row; an empty
// packing_fraction is φ = 1 and gives exactly total_mass(grid, field).
double total_mass(const CellGrid& grid, std::span<const double> field,
                  std::span<const double> packing_fraction);
// The conserved mass of `problem` (its packing_fraction).
double total_mass(const TransportProblem& problem, std::span<const double> field);

}  // namespace granmix::continuum
