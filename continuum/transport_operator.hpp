#pragma once
// The finite-volume right-hand side of the transport problem: the residual code shared by every time
// integrator (PETSc TS, CVODE, ARKODE) and by every MPI decomposition.
//
// Layout: an integrator hands over a "padded" block of whole rows, row-major: one ghost row below, the
// owned rows j = first_row .. first_row + rows − 1, one ghost row above (periodic neighbours in y, filled
// by the integrator; walls never read them). fill_lees_edwards_ghosts() then replaces the ghost rows
// that wrapped around the sheared boundary by their remapped images. x is periodic inside each row.
//
// Terms are split in two groups so that an IMEX integrator can treat them differently:
//   advection: −∂(u_x c)/∂x with u_x(y) per row, MUSCL/upwind face fluxes, plus any source term
//              (explicit in IMEX methods: its time-step limit is a CFL number, not stiff);
//   diffusion: ∂/∂x(D_xx ∂c/∂x) + (1/φ) ∂/∂y(φ D_yy ∂c/∂y), two-point fluxes, harmonic face mean of
//              φ D_yy (stiff: implicit).
// This is the conservative equation ∂(φc)/∂t + ∇·(φcu) = ∇·(φD∇c) divided by φ_j, which is constant
// along a row (so φ cancels from the x-terms). Each face flux (of φc) is computed once and applied with
// opposite signs to the two cells it separates, so the φ-weighted mass Σ φ_j c_ij changes only by
// round-off.
#include <cstdint>
#include <span>
#include <vector>

#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

enum class TermGroup { advection, diffusion, all };

struct MatrixEntry {
  std::int64_t row;     // global cell index j * nx + i
  std::int64_t column;  // global cell index
  double value;         // ∂(tendency_row)/∂c_column [1/t_i]
};

class TransportOperator {
 public:
  explicit TransportOperator(TransportProblem problem);  // validates

  const TransportProblem& problem() const { return problem_; }
  const CellGrid& grid() const { return problem_.grid; }

  // Replaces the ghost row below global row 0 (when first_row == 0) and the ghost row above global row
  // ny − 1 (when the block ends there) by their Lees–Edwards images at `time`. No-op for walls.
  void fill_lees_edwards_ghosts(double time, std::span<double> padded, int first_row, int rows) const;

  // tendency[(j − first_row) * nx + i] = the selected terms of dc/dt for owned cell (i, j).
  void evaluate(TermGroup group, double time, std::span<const double> padded, int first_row, int rows,
                std::span<double> tendency) const;

  // Jacobian entries of the selected terms for the owned rows (global indices; duplicates are to be
  // added). `padded` is the state with its raw periodic ghost rows (before fill_lees_edwards_ghosts).
  // Diffusion is exact, including the derivative of the limited remap at the sheared boundary.
  // Advection is linearised as first-order upwind (exact for the upwind scheme, an approximation for
  // MUSCL). Both are conservative (columns sum to zero with the weights φ_row), so with an exact linear
  // solve every Newton
  // update conserves mass, even an approximate one. For a given time the sparsity pattern does not
  // depend on the state (entries may be zero).
  void jacobian(TermGroup group, double time, std::span<const double> padded, int first_row, int rows,
                std::vector<MatrixEntry>& entries) const;

  // Whether the selected terms are linear (affine) in c: then one Newton iteration is exact.
  bool is_linear(TermGroup group) const;
  // Whether their Jacobian changes with time (the Lees–Edwards coupling moves with Δx(t)).
  bool jacobian_depends_on_time(TermGroup group) const;

  // Number of evaluate() calls so far (the rhs_evaluations of the performance report).
  long evaluations() const { return evaluations_; }

 private:
  void add_advection(double time, std::span<const double> padded, int first_row, int rows,
                     std::span<double> tendency) const;
  void add_diffusion(std::span<const double> padded, int first_row, int rows, std::span<double> tendency) const;
  // Harmonic mean of φ D_yy across the face above lower_row [d²/t_i].
  double face_coefficient_yy(int lower_row) const;

  TransportProblem problem_;
  std::vector<double> velocity_;  // u_x per row [d/t_i]
  bool any_velocity_ = false;     // some row has u_x ≠ 0
  mutable long evaluations_ = 0;
  mutable std::vector<double> face_flux_;   // scratch: fluxes of one row of faces
  mutable std::vector<double> remap_row_;   // scratch: one remapped ghost row
  mutable std::vector<double> flux_below_, flux_above_;  // scratch: y-face differences of one row
};

}  // namespace granmix::continuum
