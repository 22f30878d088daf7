#include "continuum/transport_operator.hpp"

#include <algorithm>
#include <cassert>
#include <utility>

#include "continuum/shear_remap.hpp"
#include "continuum/slope_limiter.hpp"

namespace granmix::continuum {

TransportOperator::TransportOperator(TransportProblem problem) : problem_(std::move(problem)) {
  problem_.validate();
  const auto& g = problem_.grid;
  velocity_.resize(g.ny);
  for (int j = 0; j < g.ny; ++j) {
    velocity_[j] = problem_.velocity(j);
    any_velocity_ = any_velocity_ || velocity_[j] != 0.0;
  }
  face_flux_.resize(g.nx + 1);
  remap_row_.resize(g.nx);
  flux_below_.resize(g.nx);
  flux_above_.resize(g.nx);
}

void TransportOperator::fill_lees_edwards_ghosts(double time, std::span<double> padded, int first_row,
                                                 int rows) const {
  if (problem_.y_boundary != YBoundary::lees_edwards) return;
  const auto& g = problem_.grid;
  const std::size_t nx = g.nx;
  assert(padded.size() == (rows + 2) * nx);
  const double offset = problem_.lees_edwards_offset(time);
  // c(x, y − L_y) = c(x + Δx, y): the image below is the top row shifted by −Δx.
  if (first_row == 0) {
    auto ghost = padded.subspan(0, nx);
    std::copy(ghost.begin(), ghost.end(), remap_row_.begin());
    remap_row(remap_row_, -offset, g.dx(), problem_.reconstruction, ghost);
  }
  // c(x, y + L_y) = c(x − Δx, y): the image above is the bottom row shifted by +Δx.
  if (first_row + rows == g.ny) {
    auto ghost = padded.subspan((rows + 1) * nx, nx);
    std::copy(ghost.begin(), ghost.end(), remap_row_.begin());
    remap_row(remap_row_, offset, g.dx(), problem_.reconstruction, ghost);
  }
}

double TransportOperator::face_coefficient_yy(int lower_row) const {
  const int ny = problem_.grid.ny;
  const int below = (lower_row + ny) % ny, above = (lower_row + 1) % ny;
  // φ = 1 (empty packing_fraction) multiplies exactly: the uniform-density arithmetic is unchanged.
  const double a = problem_.packing(below) * problem_.diffusivity_yy[below];
  const double b = problem_.packing(above) * problem_.diffusivity_yy[above];
  return 2.0 * a * b / (a + b);
}

void TransportOperator::evaluate(TermGroup group, double time, std::span<const double> padded, int first_row,
                                 int rows, std::span<double> tendency) const {
  ++evaluations_;
  std::fill(tendency.begin(), tendency.end(), 0.0);
  if (group != TermGroup::diffusion) add_advection(time, padded, first_row, rows, tendency);
  if (group != TermGroup::advection) add_diffusion(padded, first_row, rows, tendency);
}

void TransportOperator::add_advection(double time, std::span<const double> padded, int first_row, int rows,
                                      std::span<double> tendency) const {
  const auto& g = problem_.grid;
  const int nx = g.nx;
  const double inverse_dx = 1.0 / g.dx();
  const auto wrap = [nx](int i) { return ((i % nx) + nx) % nx; };
  for (int r = 0; r < rows; ++r) {
    const int j = first_row + r;
    const double* c = padded.data() + static_cast<std::size_t>(r + 1) * nx;
    double* out = tendency.data() + static_cast<std::size_t>(r) * nx;
    const double u = velocity_[j];
    if (nx > 1 && u != 0.0) {
      // face_flux_[i] = u c at face i + ½, reconstructed from the upwind side.
      for (int i = 0; i < nx; ++i) {
        double face_value;
        if (u > 0.0) {
          const double ci = c[i];
          face_value = ci + 0.5 * limited_slope(problem_.reconstruction, ci - c[wrap(i - 1)], c[wrap(i + 1)] - ci);
        } else {
          const int ip = wrap(i + 1);
          const double cp = c[ip];
          face_value = cp - 0.5 * limited_slope(problem_.reconstruction, cp - c[i], c[wrap(i + 2)] - cp);
        }
        face_flux_[i] = u * face_value;
      }
      for (int i = 0; i < nx; ++i) out[i] -= (face_flux_[i] - face_flux_[wrap(i - 1)]) * inverse_dx;
    }
    if (problem_.source) {
      const double y = g.y_center(j);
      for (int i = 0; i < nx; ++i) out[i] += problem_.source(g.x_center(i), y, time);
    }
  }
}

void TransportOperator::add_diffusion(std::span<const double> padded, int first_row, int rows,
                                      std::span<double> tendency) const {
  const auto& g = problem_.grid;
  const int nx = g.nx;
  const double inverse_dy2 = 1.0 / (g.dy() * g.dy());
  const double inverse_dx2 = 1.0 / (g.dx() * g.dx());
  const bool walls = problem_.y_boundary == YBoundary::walls;
  // y-faces: face r lies between padded rows r and r + 1 (global rows first_row + r − 1 and first_row + r).
  // flux_below holds (φD)_face Δc across the face under the current row; it was the face above the
  // previous row, so each face is evaluated once.
  std::vector<double>& flux_below = flux_below_;
  std::vector<double>& flux_above = flux_above_;
  const auto face_gradient = [&](int face, std::span<double> out) {
    const int lower_row = first_row + face - 1;
    if (walls && (lower_row < 0 || lower_row >= g.ny - 1)) {
      std::fill(out.begin(), out.begin() + nx, 0.0);  // no-flux wall
      return;
    }
    const double d = face_coefficient_yy(lower_row);
    const double* below = padded.data() + static_cast<std::size_t>(face) * nx;
    const double* above = below + nx;
    for (int i = 0; i < nx; ++i) out[i] = d * (above[i] - below[i]);
  };
  face_gradient(0, flux_below);
  for (int r = 0; r < rows; ++r) {
    face_gradient(r + 1, flux_above);
    const int j = first_row + r;
    const double* c = padded.data() + static_cast<std::size_t>(r + 1) * nx;
    double* out = tendency.data() + static_cast<std::size_t>(r) * nx;
    const double row_factor = inverse_dy2 / problem_.packing(j);  // divide the φc tendency by φ_j
    for (int i = 0; i < nx; ++i) out[i] += (flux_above[i] - flux_below[i]) * row_factor;
    if (nx > 1) {
      const double dxx = problem_.diffusivity_xx[j] * inverse_dx2;
      // x-faces of one row: uniform D_xx along the row, so the face value is D_xx itself.
      double left_gradient = c[0] - c[nx - 1];
      for (int i = 0; i < nx; ++i) {
        const double right_gradient = (i + 1 < nx ? c[i + 1] : c[0]) - c[i];
        out[i] += dxx * (right_gradient - left_gradient);
        left_gradient = right_gradient;
      }
    }
    flux_below.swap(flux_above);
  }
}

bool TransportOperator::jacobian_depends_on_time(TermGroup group) const {
  return group != TermGroup::advection && problem_.y_boundary == YBoundary::lees_edwards && problem_.grid.nx > 1 &&
         problem_.shear_rate != 0.0;
}

bool TransportOperator::is_linear(TermGroup group) const {
  const bool limited = problem_.reconstruction != Reconstruction::upwind;
  const bool advection_linear = !limited || problem_.grid.nx == 1 || !any_velocity_;
  const bool diffusion_linear = !limited || !jacobian_depends_on_time(TermGroup::diffusion);
  if (group == TermGroup::advection) return advection_linear;
  if (group == TermGroup::diffusion) return diffusion_linear;
  return advection_linear && diffusion_linear;
}

void TransportOperator::jacobian(TermGroup group, double time, std::span<const double> padded, int first_row,
                                 int rows, std::vector<MatrixEntry>& entries) const {
  entries.clear();
  const auto& g = problem_.grid;
  const int nx = g.nx, ny = g.ny;
  const auto wrap = [nx](int i) { return ((i % nx) + nx) % nx; };
  const auto index = [nx](int i, int j) { return static_cast<std::int64_t>(j) * nx + i; };
  if (group != TermGroup::diffusion && nx > 1) {
    const double inverse_dx = 1.0 / g.dx();
    for (int r = 0; r < rows; ++r) {
      const int j = first_row + r;
      const double u = velocity_[j];
      if (u == 0.0) continue;
      // Face i + ½ carries u c_upwind out of cell i into cell i + 1.
      for (int i = 0; i < nx; ++i) {
        const int upwind = u > 0.0 ? i : wrap(i + 1);
        entries.push_back({index(i, j), index(upwind, j), -u * inverse_dx});
        entries.push_back({index(wrap(i + 1), j), index(upwind, j), u * inverse_dx});
      }
    }
  }
  if (group == TermGroup::advection) return;
  const double inverse_dy2 = 1.0 / (g.dy() * g.dy());
  const double inverse_dx2 = 1.0 / (g.dx() * g.dx());
  const bool walls = problem_.y_boundary == YBoundary::walls;
  const double offset = problem_.lees_edwards_offset(time);
  // Couples cell (i, j) to its neighbour across a y-face with `coefficient` D_face/dy²: a plain cell, or
  // across the sheared boundary the remapped ghost, a function of source cells k−2 .. k+1 of
  // `source` (the raw neighbour row): g = f c_{k−1} + w s_{k−1} + (1−f) c_k − w s_k, w = f(1−f)/2.
  const auto couple = [&](int i, int j, int neighbour_row, const double* source, double shift, double coefficient) {
    const auto row = index(i, j);
    entries.push_back({row, row, -coefficient});
    if (shift == 0.0 || nx == 1) {
      entries.push_back({row, index(i, neighbour_row), coefficient});
      return;
    }
    const auto stencil = remap_stencil(shift, g.dx(), nx);
    const int k = i - stencil.whole_cells;
    const double f = stencil.fraction;
    if (f == 0.0) {
      entries.push_back({row, index(wrap(k), neighbour_row), coefficient});
      return;
    }
    const double w = 0.5 * f * (1.0 - f);
    const auto c = [&](int q) { return source[wrap(q)]; };
    const auto left = limited_slope_derivatives(problem_.reconstruction, c(k - 1) - c(k - 2), c(k) - c(k - 1));
    const auto right = limited_slope_derivatives(problem_.reconstruction, c(k) - c(k - 1), c(k + 1) - c(k));
    entries.push_back({row, index(wrap(k - 2), neighbour_row), coefficient * (-w * left.backward)});
    entries.push_back({row, index(wrap(k - 1), neighbour_row),
                       coefficient * (f + w * (left.backward - left.forward) + w * right.backward)});
    entries.push_back({row, index(wrap(k), neighbour_row),
                       coefficient * ((1.0 - f) + w * left.forward - w * (right.backward - right.forward))});
    entries.push_back({row, index(wrap(k + 1), neighbour_row), coefficient * (-w * right.forward)});
  };
  const double* ghost_below = padded.data();
  const double* ghost_above = padded.data() + static_cast<std::size_t>(rows + 1) * nx;
  for (int r = 0; r < rows; ++r) {
    const int j = first_row + r;
    const double row_factor = inverse_dy2 / problem_.packing(j);
    for (int i = 0; i < nx; ++i) {
      if (!(walls && j == 0)) {
        const double coefficient = face_coefficient_yy(j - 1) * row_factor;
        if (j == 0) couple(i, j, ny - 1, ghost_below, -offset, coefficient);
        else couple(i, j, j - 1, nullptr, 0.0, coefficient);
      }
      if (!(walls && j == ny - 1)) {
        const double coefficient = face_coefficient_yy(j) * row_factor;
        if (j == ny - 1) couple(i, j, 0, ghost_above, offset, coefficient);
        else couple(i, j, j + 1, nullptr, 0.0, coefficient);
      }
      if (nx > 1) {
        const double coefficient = problem_.diffusivity_xx[j] * inverse_dx2;
        entries.push_back({index(i, j), index(i, j), -2.0 * coefficient});
        entries.push_back({index(i, j), index(wrap(i - 1), j), coefficient});
        entries.push_back({index(i, j), index(wrap(i + 1), j), coefficient});
      }
    }
  }
}

}  // namespace granmix::continuum
