// SUNDIALS back ends: CVODE (BDF, all terms implicit) and ARKODE ARKStep (ImEx: advection explicit,
// diffusion implicit), on one rank with a serial N_Vector. Newton systems M δ = r, M = I − γ J, are
// solved by GMRES with the difference-quotient Jacobian-vector product of the true right-hand side,
// preconditioned by an exact LU factorisation (PETSc, one rank) of I − γ J_approx from the shared
// TransportOperator::jacobian. For linear right-hand sides the preconditioner is the inverse and GMRES
// converges in one iteration; for limited (nonlinear) advection it is a close, conservative
// approximation.
#include <arkode/arkode_arkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <petscksp.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include <stdexcept>
#include <string>

#include "continuum/detail/integrator_backends.hpp"
#include "continuum/detail/newton_matrix.hpp"
#include "continuum/transport_operator.hpp"

namespace granmix::continuum::detail {

namespace {

void check_flag(int flag, const char* call) {
  if (flag < 0)
    throw std::runtime_error(std::string("SUNDIALS call failed (flag ") + std::to_string(flag) +
                             "): " + call);
}
#define GRANMIX_SUNDIALS(call) check_flag((call), #call)

void check_petsc(PetscErrorCode code, const char* call) {
  if (code != 0) throw std::runtime_error(std::string("PETSc call failed: ") + call);
}
#define GRANMIX_PETSC(call) check_petsc((call), #call)

// GMRES tolerance as a fraction of the nonlinear tolerance (SUNDIALS default 0.05). Smaller, because
// the total mass moves by the linear residual: with the exact-LU preconditioner one or two iterations
// reach it.
constexpr double linear_tolerance_factor = 1e-4;
// With the ILU(0) preconditioner of large grids the (left-)preconditioned residual that GMRES tests
// understates the true one, so the factor is smaller: CVODE mass drift 1.2e-12 at 256² with 1e-4, 5e-14 here.
constexpr double linear_tolerance_factor_ilu = 1e-6;
// Krylov subspace dimension (SUNDIALS default 5 is too small when the preconditioner is approximate).
constexpr int krylov_dimension = 30;

class SundialsIntegrator final : public TimeIntegrator {
 public:
  SundialsIntegrator(const TransportProblem& problem, const IntegratorSettings& settings,
                     std::span<const double> initial_field)
      : operator_(problem), settings_(settings) {
    const auto& grid = operator_.grid();
    const sunindextype cells = grid.cells();
    padded_.resize(static_cast<std::size_t>(grid.ny + 2) * grid.nx);
    GRANMIX_SUNDIALS(SUNContext_Create(nullptr, &context_));
    state_ = N_VNew_Serial(cells, context_);
    if (state_ == nullptr) throw std::runtime_error("N_VNew_Serial failed");
    std::copy(initial_field.begin(), initial_field.end(), N_VGetArrayPointer(state_));
    linear_solver_ = SUNLinSol_SPGMR(state_, SUN_PREC_LEFT, krylov_dimension, context_);
    if (linear_solver_ == nullptr) throw std::runtime_error("SUNLinSol_SPGMR failed");
    preconditioner_ = default_linear_solver(grid);
    const double epsilon_linear =
        preconditioner_ == LinearSolver::direct_lu ? linear_tolerance_factor : linear_tolerance_factor_ilu;

    if (settings.kind == IntegratorKind::cvode) {
      implicit_group_ = TermGroup::all;
      memory_ = CVodeCreate(CV_BDF, context_);
      if (memory_ == nullptr) throw std::runtime_error("CVodeCreate failed");
      GRANMIX_SUNDIALS(CVodeInit(memory_, &SundialsIntegrator::rhs_all, 0.0, state_));
      GRANMIX_SUNDIALS(CVodeSetUserData(memory_, this));
      GRANMIX_SUNDIALS(CVodeSStolerances(memory_, settings.relative_tolerance, settings.absolute_tolerance));
      GRANMIX_SUNDIALS(CVodeSetMaxNumSteps(memory_, settings.max_steps));
      if (settings.initial_step > 0.0) GRANMIX_SUNDIALS(CVodeSetInitStep(memory_, settings.initial_step));
      GRANMIX_SUNDIALS(CVodeSetLinearSolver(memory_, linear_solver_, nullptr));
      GRANMIX_SUNDIALS(CVodeSetPreconditioner(memory_, &SundialsIntegrator::preconditioner_setup,
                                              &SundialsIntegrator::preconditioner_solve));
      GRANMIX_SUNDIALS(CVodeSetEpsLin(memory_, epsilon_linear));
    } else {
      implicit_group_ = TermGroup::diffusion;
      memory_ = ARKStepCreate(&SundialsIntegrator::rhs_advection, &SundialsIntegrator::rhs_diffusion, 0.0,
                              state_, context_);
      if (memory_ == nullptr) throw std::runtime_error("ARKStepCreate failed");
      GRANMIX_SUNDIALS(ARKStepSetUserData(memory_, this));
      GRANMIX_SUNDIALS(
          ARKStepSStolerances(memory_, settings.relative_tolerance, settings.absolute_tolerance));
      GRANMIX_SUNDIALS(ARKStepSetMaxNumSteps(memory_, settings.max_steps));
      if (settings.fixed_step > 0.0)
        GRANMIX_SUNDIALS(ARKStepSetFixedStep(memory_, settings.fixed_step));
      else if (settings.initial_step > 0.0)
        GRANMIX_SUNDIALS(ARKStepSetInitStep(memory_, settings.initial_step));
      GRANMIX_SUNDIALS(ARKStepSetLinearSolver(memory_, linear_solver_, nullptr));
      GRANMIX_SUNDIALS(ARKStepSetPreconditioner(memory_, &SundialsIntegrator::preconditioner_setup,
                                                &SundialsIntegrator::preconditioner_solve));
      GRANMIX_SUNDIALS(ARKStepSetEpsLin(memory_, epsilon_linear));
      // A linear implicit part needs one Newton iteration; declaring it avoids ARKODE's nonlinear
      // convergence test, which cannot pass at round-off-level tolerances.
      if (operator_.is_linear(TermGroup::diffusion))
        GRANMIX_SUNDIALS(
            ARKStepSetLinear(memory_, operator_.jacobian_depends_on_time(TermGroup::diffusion) ? 1 : 0));
    }

    GRANMIX_PETSC(MatCreate(PETSC_COMM_SELF, &newton_matrix_));
    GRANMIX_PETSC(MatSetSizes(newton_matrix_, cells, cells, cells, cells));
    GRANMIX_PETSC(MatSetType(newton_matrix_, MATSEQAIJ));  // pattern set by NewtonMatrix (COO)
    GRANMIX_PETSC(KSPCreate(PETSC_COMM_SELF, &factorisation_));
    GRANMIX_PETSC(KSPSetType(factorisation_, KSPPREONLY));
    PC pc = nullptr;
    GRANMIX_PETSC(KSPGetPC(factorisation_, &pc));
    // The preconditioner of SUNDIALS' GMRES by problem size (default_linear_solver): the exact LU
    // (GMRES then converges in one iteration) or ILU(0) (a few iterations, no fill-in).
    GRANMIX_PETSC(PCSetType(pc, preconditioner_ == LinearSolver::direct_lu ? PCLU : PCILU));
    GRANMIX_PETSC(KSPSetOptionsPrefix(factorisation_, "sundials_pc_"));
    GRANMIX_PETSC(KSPSetFromOptions(factorisation_));
    GRANMIX_PETSC(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, cells, nullptr, &rhs_view_));
    GRANMIX_PETSC(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, cells, nullptr, &solution_view_));
  }

  ~SundialsIntegrator() override {
    VecDestroy(&solution_view_);
    VecDestroy(&rhs_view_);
    KSPDestroy(&factorisation_);
    MatDestroy(&newton_matrix_);
    if (settings_.kind == IntegratorKind::cvode)
      CVodeFree(&memory_);
    else
      ARKStepFree(&memory_);
    SUNLinSolFree(linear_solver_);
    N_VDestroy(state_);
    SUNContext_Free(&context_);
  }

  void advance_to(double time) override {
    if (time <= time_) return;
    realtype reached = time_;
    if (settings_.kind == IntegratorKind::cvode) {
      GRANMIX_SUNDIALS(CVodeSetStopTime(memory_, time));
      GRANMIX_SUNDIALS(CVode(memory_, time, state_, &reached, CV_NORMAL));
    } else {
      GRANMIX_SUNDIALS(ARKStepSetStopTime(memory_, time));
      GRANMIX_SUNDIALS(ARKStepEvolve(memory_, time, state_, &reached, ARK_NORMAL));
    }
    time_ = time;  // the stop time is hit exactly
  }

  double time() const override { return time_; }

  std::vector<double> gather_field() const override {
    const double* values = N_VGetArrayPointer(state_);
    return std::vector<double>(values, values + operator_.grid().cells());
  }

  IntegratorStatistics statistics() const override {
    IntegratorStatistics stats;
    long steps = 0, failures = 0, nonlinear = 0, linear = 0, preconditioner = 0;
    if (settings_.kind == IntegratorKind::cvode) {
      CVodeGetNumSteps(memory_, &steps);
      CVodeGetNumErrTestFails(memory_, &failures);
      CVodeGetNumNonlinSolvIters(memory_, &nonlinear);
      CVodeGetNumLinIters(memory_, &linear);
      CVodeGetNumPrecEvals(memory_, &preconditioner);
    } else {
      ARKStepGetNumSteps(memory_, &steps);
      ARKStepGetNumErrTestFails(memory_, &failures);
      ARKStepGetNumNonlinSolvIters(memory_, &nonlinear);
      ARKStepGetNumLinIters(memory_, &linear);
      ARKStepGetNumPrecEvals(memory_, &preconditioner);
    }
    stats.steps = steps;
    stats.rejected_steps = failures;
    stats.nonlinear_iterations = nonlinear;
    stats.linear_iterations = linear;
    stats.jacobian_evaluations = preconditioner;
    stats.rhs_evaluations = operator_.evaluations();
    return stats;
  }

  std::string description() const override {
    return std::string(settings_.kind == IntegratorKind::cvode ? "SUNDIALS CVODE BDF"
                                                               : "SUNDIALS ARKODE ARKStep ImEx") +
           ", GMRES preconditioned by " + (preconditioner_ == LinearSolver::direct_lu ? "LU" : "ILU(0)");
  }

 private:
  // Copies y into the padded block with its periodic (and sheared) ghost rows.
  // `remap`: false leaves the raw periodic rows in the ghosts (what the Jacobian expects).
  std::span<const double> pad(double t, N_Vector y, bool remap = true) {
    const auto& grid = operator_.grid();
    const std::size_t nx = grid.nx, ny = grid.ny;
    const double* values = N_VGetArrayPointer(y);
    std::copy(values, values + nx * ny, padded_.begin() + nx);
    std::copy(values + (ny - 1) * nx, values + ny * nx, padded_.begin());  // below row 0: row ny − 1
    std::copy(values, values + nx, padded_.begin() + (ny + 1) * nx);       // above row ny − 1: row 0
    if (remap) operator_.fill_lees_edwards_ghosts(t, padded_, 0, grid.ny);
    return padded_;
  }

  int evaluate(TermGroup group, realtype t, N_Vector y, N_Vector ydot) {
    try {
      const auto padded = pad(t, y);
      operator_.evaluate(group, t, padded, 0, operator_.grid().ny,
                         std::span<double>(N_VGetArrayPointer(ydot), operator_.grid().cells()));
      return 0;
    } catch (...) {
      return -1;  // unrecoverable: SUNDIALS stops and reports a right-hand-side failure
    }
  }

  static int rhs_all(realtype t, N_Vector y, N_Vector ydot, void* data) {
    return static_cast<SundialsIntegrator*>(data)->evaluate(TermGroup::all, t, y, ydot);
  }
  static int rhs_advection(realtype t, N_Vector y, N_Vector ydot, void* data) {
    return static_cast<SundialsIntegrator*>(data)->evaluate(TermGroup::advection, t, y, ydot);
  }
  static int rhs_diffusion(realtype t, N_Vector y, N_Vector ydot, void* data) {
    return static_cast<SundialsIntegrator*>(data)->evaluate(TermGroup::diffusion, t, y, ydot);
  }

  // Assembles and factorises M = I − γ J_approx(t).
  static int preconditioner_setup(realtype t, N_Vector y, N_Vector, booleantype,
                                  booleantype* jacobian_current, realtype gamma, void* data) {
    auto* self = static_cast<SundialsIntegrator*>(data);
    const auto padded = self->pad(t, y, false);
    self->operator_.jacobian(self->implicit_group_, t, padded, 0, self->operator_.grid().ny, self->entries_);
    const PetscInt cells = self->operator_.grid().cells();
    if (self->newton_assembly_.assemble(self->newton_matrix_, self->entries_,
                                        jacobian_pattern_key(self->operator_, t), 0, cells, -gamma, 1.0) != 0)
      return -1;
    if (KSPSetOperators(self->factorisation_, self->newton_matrix_, self->newton_matrix_) != 0) return -1;
    if (KSPSetUp(self->factorisation_) != 0) return -1;
    *jacobian_current = SUNTRUE;
    return 0;
  }

  static int preconditioner_solve(realtype, N_Vector, N_Vector, N_Vector r, N_Vector z, realtype, realtype,
                                  int, void* data) {
    auto* self = static_cast<SundialsIntegrator*>(data);
    if (VecPlaceArray(self->rhs_view_, N_VGetArrayPointer(r)) != 0) return -1;
    if (VecPlaceArray(self->solution_view_, N_VGetArrayPointer(z)) != 0) return -1;
    const bool solved = KSPSolve(self->factorisation_, self->rhs_view_, self->solution_view_) == 0;
    VecResetArray(self->rhs_view_);
    VecResetArray(self->solution_view_);
    return solved ? 0 : -1;
  }

  TransportOperator operator_;
  IntegratorSettings settings_;
  TermGroup implicit_group_ = TermGroup::all;
  SUNContext context_ = nullptr;
  N_Vector state_ = nullptr;
  SUNLinearSolver linear_solver_ = nullptr;
  void* memory_ = nullptr;
  double time_ = 0.0;
  std::vector<double> padded_;
  std::vector<MatrixEntry> entries_;
  Mat newton_matrix_ = nullptr;
  KSP factorisation_ = nullptr;  // the preconditioner solve (LU or ILU(0))
  LinearSolver preconditioner_ = LinearSolver::direct_lu;
  Vec rhs_view_ = nullptr;
  Vec solution_view_ = nullptr;
  NewtonMatrix newton_assembly_;
};

}  // namespace

std::unique_ptr<TimeIntegrator> make_sundials_integrator(const TransportProblem& problem,
                                                         const IntegratorSettings& settings,
                                                         std::span<const double> initial_field) {
  return std::make_unique<SundialsIntegrator>(problem, settings, initial_field);
}

}  // namespace granmix::continuum::detail
