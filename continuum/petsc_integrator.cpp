// PETSc TS back end. The grid is a 1D DMDA over the rows (y) with one degree of freedom per cell of a
// row (dof = nx), so the decomposition over MPI ranks is by whole rows and the DMDA's ghost rows are
// exactly the one-row y-stencil of the diffusion flux; the x-periodicity lives inside each row.
#include <petscdmda.h>
#include <petscts.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "continuum/detail/integrator_backends.hpp"
#include "continuum/detail/newton_matrix.hpp"
#include "continuum/transport_operator.hpp"

namespace granmix::continuum::detail {

namespace {

void check(PetscErrorCode code, const char* call) {
  if (code != 0)
    throw std::runtime_error(std::string("PETSc call failed (error ") + std::to_string(code) + "): " + call);
}
#define GRANMIX_PETSC(call) check((call), #call)

// Nonlinear solve per stage. Tight, because the three integrators are compared at their error
// tolerances and mass conservation relies on converged (or exactly linear) stages: relative residual
// reduction 1e-10, absolute residual 1e-13 (residuals are O(c/Δt) with c ≤ 1), step 1e-12 relative.
constexpr PetscReal newton_relative_tolerance = 1e-10;
constexpr PetscReal newton_absolute_tolerance = 1e-13;
constexpr PetscReal newton_step_tolerance = 1e-12;
constexpr PetscInt newton_max_iterations = 30;

class PetscIntegrator final : public TimeIntegrator {
 public:
  PetscIntegrator(const TransportProblem& problem, const IntegratorSettings& settings,
                  std::span<const double> initial_field, MPI_Comm communicator)
      : operator_(problem), settings_(settings) {
    const auto& grid = operator_.grid();
    const DMBoundaryType y_boundary =
        problem.y_boundary == YBoundary::lees_edwards ? DM_BOUNDARY_PERIODIC : DM_BOUNDARY_GHOSTED;
    constexpr PetscInt stencil_rows = 1;  // diffusion couples neighbouring rows only; advection is along x
    GRANMIX_PETSC(DMDACreate1d(communicator, y_boundary, grid.ny, grid.nx, stencil_rows, nullptr, &rows_dm_));
    GRANMIX_PETSC(DMSetUp(rows_dm_));
    PetscInt first = 0, count = 0;
    GRANMIX_PETSC(DMDAGetCorners(rows_dm_, &first, nullptr, nullptr, &count, nullptr, nullptr));
    first_row_ = static_cast<int>(first);
    rows_ = static_cast<int>(count);
    GRANMIX_PETSC(DMCreateGlobalVector(rows_dm_, &state_));
    GRANMIX_PETSC(DMCreateLocalVector(rows_dm_, &local_));
    {
      PetscScalar* values = nullptr;
      GRANMIX_PETSC(VecGetArray(state_, &values));
      const std::size_t offset = static_cast<std::size_t>(first_row_) * grid.nx;
      for (std::size_t k = 0; k < static_cast<std::size_t>(rows_) * grid.nx; ++k)
        values[k] = initial_field[offset + k];
      GRANMIX_PETSC(VecRestoreArray(state_, &values));
    }
    const PetscInt local_cells = static_cast<PetscInt>(rows_) * grid.nx;
    GRANMIX_PETSC(MatCreate(communicator, &jacobian_));
    GRANMIX_PETSC(MatSetSizes(jacobian_, local_cells, local_cells, grid.cells(), grid.cells()));
    GRANMIX_PETSC(MatSetType(jacobian_, MATAIJ));  // pattern set by NewtonMatrix (COO)

    GRANMIX_PETSC(TSCreate(communicator, &ts_));
    GRANMIX_PETSC(TSSetProblemType(ts_, TS_NONLINEAR));
    GRANMIX_PETSC(TSSetType(ts_, settings.petsc_ts_type.c_str()));
    GRANMIX_PETSC(TSSetTime(ts_, 0.0));
    GRANMIX_PETSC(TSSetMaxSteps(ts_, static_cast<PetscInt>(settings.max_steps)));
    GRANMIX_PETSC(TSSetExactFinalTime(ts_, TS_EXACTFINALTIME_MATCHSTEP));
    GRANMIX_PETSC(
        TSSetTolerances(ts_, settings.absolute_tolerance, nullptr, settings.relative_tolerance, nullptr));
    const double first_step = settings.fixed_step > 0.0   ? settings.fixed_step
                              : settings.initial_step > 0 ? settings.initial_step
                                                          : IntegratorSettings::initial_step_fallback;
    GRANMIX_PETSC(TSSetTimeStep(ts_, first_step));
    GRANMIX_PETSC(
        TSSetMaxSNESFailures(ts_, -1));  // a failed stage solve shrinks the step instead of aborting
    if (settings.fixed_step > 0.0) {
      TSAdapt adapt = nullptr;
      GRANMIX_PETSC(TSGetAdapt(ts_, &adapt));
      GRANMIX_PETSC(TSAdaptSetType(adapt, TSADAPTNONE));
    }
    SNES snes = nullptr;
    GRANMIX_PETSC(TSGetSNES(ts_, &snes));
    GRANMIX_PETSC(SNESSetTolerances(snes, newton_absolute_tolerance, newton_relative_tolerance,
                                    newton_step_tolerance, newton_max_iterations, PETSC_DEFAULT));
    SNESLineSearch line_search = nullptr;
    GRANMIX_PETSC(SNESGetLineSearch(snes, &line_search));
    GRANMIX_PETSC(SNESLineSearchSetType(line_search, SNESLINESEARCHBASIC));
    KSP ksp = nullptr;
    GRANMIX_PETSC(SNESGetKSP(snes, &ksp));
    // The linear solver by problem size (default_linear_solver). LU across ranks is SuperLU_dist (MUMPS
    // in PETSc 3.18 gave wrong solves after COO value updates of the same pattern: the 2-rank test went
    // unstable with it); ILU(0) across ranks is per rank, inside block Jacobi.
    PetscMPIInt ranks = 1;
    MPI_Comm_size(communicator, &ranks);
    PC pc = nullptr;
    GRANMIX_PETSC(KSPGetPC(ksp, &pc));
    linear_solver_ = default_linear_solver(grid);
    if (linear_solver_ == LinearSolver::direct_lu) {
      GRANMIX_PETSC(KSPSetType(ksp, KSPPREONLY));
      GRANMIX_PETSC(PCSetType(pc, PCLU));
      if (ranks > 1) GRANMIX_PETSC(PCFactorSetMatSolverType(pc, MATSOLVERSUPERLU_DIST));
    } else {
      GRANMIX_PETSC(KSPSetType(ksp, KSPGMRES));
      GRANMIX_PETSC(KSPSetTolerances(ksp, krylov_relative_tolerance, krylov_absolute_tolerance, PETSC_DEFAULT,
                                     PETSC_DEFAULT));
      GRANMIX_PETSC(PCSetType(pc, ranks > 1 ? PCBJACOBI : PCILU));  // block Jacobi's blocks default to ILU(0)
    }
    GRANMIX_PETSC(TSSetFromOptions(ts_));  // -ts_type, -ts_adapt_*, -snes_*, -ksp_*, -pc_* override

    TSType type = nullptr;
    GRANMIX_PETSC(TSGetType(ts_, &type));
    type_name_ = type;
    if (type_name_ == TSARKIMEX) {
      explicit_group_ = TermGroup::advection;
      implicit_group_ = TermGroup::diffusion;
    } else if (type_name_ == TSEULER || type_name_ == TSRK || type_name_ == TSSSP) {
      explicit_group_ = TermGroup::all;
      has_implicit_ = false;
    } else {
      implicit_group_ = TermGroup::all;
      has_explicit_ = false;
    }
    constant_jacobian_ = !operator_.jacobian_depends_on_time(implicit_group_);
    if (has_implicit_ && operator_.is_linear(implicit_group_)) {
      // One exact linear solve per stage; no Newton iteration needed (options may still override).
      GRANMIX_PETSC(TSSetProblemType(ts_, TS_LINEAR));
      GRANMIX_PETSC(SNESSetType(snes, SNESKSPONLY));
      GRANMIX_PETSC(SNESSetFromOptions(snes));
    }
    if (has_explicit_) GRANMIX_PETSC(TSSetRHSFunction(ts_, nullptr, &PetscIntegrator::rhs_function, this));
    if (has_implicit_) {
      GRANMIX_PETSC(TSSetIFunction(ts_, nullptr, &PetscIntegrator::i_function, this));
      GRANMIX_PETSC(TSSetIJacobian(ts_, jacobian_, jacobian_, &PetscIntegrator::i_jacobian, this));
    }
    GRANMIX_PETSC(TSSetSolution(ts_, state_));
  }

  ~PetscIntegrator() override {
    TSDestroy(&ts_);
    MatDestroy(&jacobian_);
    VecDestroy(&local_);
    VecDestroy(&state_);
    DMDestroy(&rows_dm_);
  }

  void advance_to(double time) override {
    if (time <= this->time()) return;
    GRANMIX_PETSC(TSSetMaxTime(ts_, time));
    GRANMIX_PETSC(TSSolve(ts_, state_));
    TSConvergedReason reason;
    GRANMIX_PETSC(TSGetConvergedReason(ts_, &reason));
    if (reason < 0)
      throw std::runtime_error("PETSc TS " + type_name_ + " failed at t = " + std::to_string(this->time()) +
                               " (TSConvergedReason " + std::to_string(static_cast<int>(reason)) + ")");
  }

  double time() const override {
    PetscReal t = 0.0;
    check(TSGetTime(ts_, &t), "TSGetTime");
    return t;
  }

  std::vector<double> gather_field() const override {
    VecScatter scatter = nullptr;
    Vec everything = nullptr;
    check(VecScatterCreateToAll(state_, &scatter, &everything), "VecScatterCreateToAll");
    check(VecScatterBegin(scatter, state_, everything, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(scatter, state_, everything, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* values = nullptr;
    check(VecGetArrayRead(everything, &values), "VecGetArrayRead");
    std::vector<double> field(values, values + operator_.grid().cells());
    check(VecRestoreArrayRead(everything, &values), "VecRestoreArrayRead");
    VecScatterDestroy(&scatter);
    VecDestroy(&everything);
    return field;
  }

  IntegratorStatistics statistics() const override {
    IntegratorStatistics stats;
    PetscInt steps = 0, rejected = 0, nonlinear = 0, linear = 0;
    check(TSGetStepNumber(ts_, &steps), "TSGetStepNumber");
    check(TSGetStepRejections(ts_, &rejected), "TSGetStepRejections");
    check(TSGetSNESIterations(ts_, &nonlinear), "TSGetSNESIterations");
    check(TSGetKSPIterations(ts_, &linear), "TSGetKSPIterations");
    stats.steps = steps;
    stats.rejected_steps = rejected;
    stats.nonlinear_iterations = nonlinear;
    stats.linear_iterations = linear;
    stats.rhs_evaluations = operator_.evaluations();
    stats.jacobian_evaluations = jacobian_evaluations_;
    return stats;
  }

  std::string description() const override {
    KSP ksp = nullptr;
    SNES snes = nullptr;
    KSPType ksp_type = nullptr;
    PC pc = nullptr;
    PCType pc_type = nullptr;
    check(TSGetSNES(ts_, &snes), "TSGetSNES");
    check(SNESGetKSP(snes, &ksp), "SNESGetKSP");
    check(KSPGetType(ksp, &ksp_type), "KSPGetType");
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCGetType(pc, &pc_type), "PCGetType");
    // What runs, after the options database: e.g. "PETSc TS arkimex, KSP gmres + PC ilu".
    return "PETSc TS " + type_name_ + ", KSP " + ksp_type + " + PC " + pc_type;
  }

 private:
  // tendency = selected terms of dc/dt at (t, U), on the owned rows.
  PetscErrorCode evaluate(TermGroup group, PetscReal t, Vec U, Vec tendency) {
    PetscFunctionBeginUser;
    const std::size_t nx = operator_.grid().nx;
    PetscCall(DMGlobalToLocalBegin(rows_dm_, U, INSERT_VALUES, local_));
    PetscCall(DMGlobalToLocalEnd(rows_dm_, U, INSERT_VALUES, local_));
    PetscScalar* padded = nullptr;
    PetscScalar* out = nullptr;
    PetscCall(VecGetArray(local_, &padded));
    PetscCall(VecGetArray(tendency, &out));
    const std::span<double> padded_span(padded, (rows_ + 2) * nx);
    operator_.fill_lees_edwards_ghosts(t, padded_span, first_row_, rows_);
    operator_.evaluate(group, t, padded_span, first_row_, rows_, std::span<double>(out, rows_ * nx));
    PetscCall(VecRestoreArray(tendency, &out));
    PetscCall(VecRestoreArray(local_, &padded));
    PetscFunctionReturn(0);
  }

  static PetscErrorCode rhs_function(TS, PetscReal t, Vec U, Vec F, void* context) {
    auto* self = static_cast<PetscIntegrator*>(context);
    return self->evaluate(self->explicit_group_, t, U, F);
  }

  // F(t, U, U̇) = U̇ − f_implicit(t, U).
  static PetscErrorCode i_function(TS, PetscReal t, Vec U, Vec Udot, Vec F, void* context) {
    PetscFunctionBeginUser;
    auto* self = static_cast<PetscIntegrator*>(context);
    PetscCall(self->evaluate(self->implicit_group_, t, U, F));
    PetscCall(VecAYPX(F, -1.0, Udot));
    PetscFunctionReturn(0);
  }

  // dF/dU + shift dF/dU̇ = shift I − ∂f_implicit/∂U. A Jacobian that depends neither on time nor on the
  // state is kept while the shift is unchanged (the stages of one ARKIMEX step share it), so the LU
  // factorisation is reused.
  static PetscErrorCode i_jacobian(TS, PetscReal t, Vec U, Vec, PetscReal shift, Mat, Mat P, void* context) {
    PetscFunctionBeginUser;
    auto* self = static_cast<PetscIntegrator*>(context);
    if (self->constant_jacobian_ && self->assembled_shift_ == shift) PetscFunctionReturn(0);
    ++self->jacobian_evaluations_;
    PetscCall(DMGlobalToLocalBegin(self->rows_dm_, U, INSERT_VALUES, self->local_));
    PetscCall(DMGlobalToLocalEnd(self->rows_dm_, U, INSERT_VALUES, self->local_));
    const PetscScalar* padded = nullptr;
    PetscCall(VecGetArrayRead(self->local_, &padded));
    const std::size_t nx = self->operator_.grid().nx;
    self->operator_.jacobian(self->implicit_group_, t,
                             std::span<const double>(padded, (self->rows_ + 2) * nx), self->first_row_,
                             self->rows_, self->entries_);
    PetscCall(VecRestoreArrayRead(self->local_, &padded));
    const PetscInt begin = static_cast<PetscInt>(self->first_row_) * self->operator_.grid().nx;
    const PetscInt end = begin + static_cast<PetscInt>(self->rows_) * self->operator_.grid().nx;
    PetscCall(self->newton_matrix_.assemble(P, self->entries_, jacobian_pattern_key(self->operator_, t),
                                            begin, end, -1.0, shift));
    self->assembled_shift_ = shift;
    PetscFunctionReturn(0);
  }

  TransportOperator operator_;
  IntegratorSettings settings_;
  DM rows_dm_ = nullptr;
  TS ts_ = nullptr;
  Vec state_ = nullptr;
  Vec local_ = nullptr;
  Mat jacobian_ = nullptr;
  int first_row_ = 0;
  int rows_ = 0;
  std::string type_name_;
  TermGroup explicit_group_ = TermGroup::advection;
  TermGroup implicit_group_ = TermGroup::diffusion;
  bool has_explicit_ = true;
  bool has_implicit_ = true;
  NewtonMatrix newton_matrix_;
  LinearSolver linear_solver_ = LinearSolver::direct_lu;
  bool constant_jacobian_ = false;
  double assembled_shift_ = -1.0;  // shifts are positive: -1 means nothing assembled yet
  long jacobian_evaluations_ = 0;
  std::vector<MatrixEntry> entries_;
};

}  // namespace

std::unique_ptr<TimeIntegrator> make_petsc_integrator(const TransportProblem& problem,
                                                      const IntegratorSettings& settings,
                                                      std::span<const double> initial_field,
                                                      MPI_Comm communicator) {
  return std::make_unique<PetscIntegrator>(problem, settings, initial_field, communicator);
}

}  // namespace granmix::continuum::detail
