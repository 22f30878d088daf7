// Exact solutions: the diffusing step with its periodic images (1D and 2D) and the sheared Kelvin mode
// with advection + diffusion + Lees–Edwards (DESIGN.md §3).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/mixing.hpp"
#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using namespace testing;

// The step starts discontinuous; its cell averages are exact but the scheme's O(dy²) truncation error
// acts on a profile of width σ, so the error scales like (dy/σ)². Observed max error (printed, and in
// docs/verification-continuum.md) 2.5e-5 at 256 cells; 1e-4 is 4x that and 100x below a
// wrong-image or wrong-D error (a periodic image missing changes c by ~1e-2 at σ = 0.2 L).
constexpr double step_max_error = 1e-4;
// Tight integrator tolerances so that the printed errors are spatial.
constexpr double exact_rtol = 1e-9, exact_atol = 1e-11;

// Exact cell averages of the diffusing periodic stripe [lower, upper) along a line of `cells` cells.
std::vector<double> stripe_exact(int cells, double length, double diffusivity, double time, double lower,
                                 double upper) {
  return common::periodic_erf_profile(cells, length, std::sqrt(2.0 * diffusivity * time), lower, upper);
}

TEST(ErfStep, OneDimensionalStepWithPeriodicImages) {
  // σ = sqrt(2 D t) = 0.2 L_y: the two interfaces overlap and the images at ±L_y contribute.
  const CellGrid grid{1, 256, 1.0, 1.0};
  const double diffusivity = 0.01, end_time = 2.0;
  for (auto kind : {IntegratorKind::petsc, IntegratorKind::cvode, IntegratorKind::arkode}) {
    auto problem = TransportProblem::uniform(grid, 0.0, diffusivity);
    const auto result = run(problem, tight(kind, exact_rtol, exact_atol), red_lower_half(grid), end_time);
    const auto exact = stripe_exact(grid.ny, grid.height, diffusivity, end_time, 0.0, 0.5 * grid.height);
    const double error = max_difference(result.field, exact);
    std::printf("[erf 1D %s] max error %.3e, steps %ld\n", to_string(kind).c_str(), error, result.statistics.steps);
    EXPECT_LT(error, step_max_error) << to_string(kind);
  }
}

TEST(ErfStep, TwoDimensionalVerticalStripeDiffusesAlongX) {
  // Red in x < L_x/2, no shear: the x-flux with D_xx (different from D_yy) gives the same erf in x.
  const CellGrid grid{256, 4, 1.0, 0.25};
  const double diffusivity_xx = 0.01, end_time = 2.0;
  auto problem = TransportProblem::uniform(grid, 0.0, 0.5);
  problem.diffusivity_xx.assign(grid.ny, diffusivity_xx);
  const auto initial = sample(grid, [&](double x, double) { return x < 0.5 * grid.width ? 1.0 : 0.0; });
  const auto result = run(problem, tight(IntegratorKind::petsc, exact_rtol, exact_atol), initial, end_time);
  const auto exact = stripe_exact(grid.nx, grid.width, diffusivity_xx, end_time, 0.0, 0.5 * grid.width);
  double error = 0;
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) error = std::max(error, std::abs(result.field[j * grid.nx + i] - exact[i]));
  std::printf("[erf 2D vertical stripe] max error %.3e\n", error);
  EXPECT_LT(error, step_max_error);
}

TEST(ErfStep, TwoDimensionalShearedHorizontalStripe) {
  // Red below L_y/2 under shear with Lees–Edwards: the exact solution is the 1D erf in every column.
  const CellGrid grid{4, 256, 1.0, 1.0};
  const double diffusivity = 0.01, end_time = 2.0;
  auto problem = TransportProblem::uniform(grid, 1.0, diffusivity);
  const auto result = run(problem, tight(IntegratorKind::petsc, exact_rtol, exact_atol), red_lower_half(grid), end_time);
  const auto exact = stripe_exact(grid.ny, grid.height, diffusivity, end_time, 0.0, 0.5 * grid.height);
  double error = 0;
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) error = std::max(error, std::abs(result.field[j * grid.nx + i] - exact[j]));
  std::printf("[erf 2D sheared stripe] max error %.3e\n", error);
  EXPECT_LT(error, step_max_error);
}

// The sheared Kelvin mode c = c0 + A(t) cos(k_x x + k_y(t)(y − L_y/2) + k_y0 L_y/2), k_y = k_y0 − γ̇k_x t,
// A = A0 exp(−D[k_x²t + k_y0²t − γ̇k_xk_y0 t² + γ̇²k_x²t³/3]) (DESIGN.md §3; the phase k_y(t)(y − L_y/2)
// because u = γ̇(y − L_y/2) here). Cell averages of a plane wave carry the factors sinc(k dx/2).
std::vector<double> kelvin_exact(const CellGrid& grid, double shear_rate, double diffusivity, double kx, double ky0,
                                 double c0, double a0, double t) {
  const double ky = ky0 - shear_rate * kx * t;
  const double decay = diffusivity * (kx * kx * t + ky0 * ky0 * t - shear_rate * kx * ky0 * t * t +
                                      shear_rate * shear_rate * kx * kx * t * t * t / 3.0);
  const double amplitude = a0 * std::exp(-decay) * sinc(0.5 * kx * grid.dx()) * sinc(0.5 * ky * grid.dy());
  return sample(grid, [&](double x, double y) {
    return c0 + amplitude * std::cos(kx * x + ky * (y - 0.5 * grid.height) + 0.5 * ky0 * grid.height);
  });
}

// Observed max errors of the Kelvin mode with MC at t = 1.3 (fractional shift 0.3 L_x): 2.3e-3, 3.9e-4,
// 9.5e-5 on 32², 64², 128² (docs/verification-continuum.md); the bound at 64² is twice the observed
// error, far below the O(A0) = 0.15 error of a wrong-sign offset or a missing remap. The observed order
// is ≈ 2 or above; 1.8 allows the limiter's clipping at extrema (O(dx²) in a few cells, which the max
// norm sees). The suite uses 32, 48, 64 to stay fast; 128² is in the docs.
constexpr double kelvin_max_error_64 = 8e-4;
constexpr double kelvin_min_order = 1.8;

TEST(KelvinMode, ShearedModeWithLeesEdwardsMatchesExactSolution) {
  const double shear_rate = 1.0, diffusivity = 0.005, end_time = 1.3, c0 = 0.5, a0 = 0.25;
  const double kx = two_pi, ky0 = two_pi;
  std::vector<double> spacing, error;
  for (int n : {32, 48, 64}) {
    const CellGrid grid{n, n, 1.0, 1.0};
    auto problem = TransportProblem::uniform(grid, shear_rate, diffusivity);
    const auto initial = kelvin_exact(grid, shear_rate, diffusivity, kx, ky0, c0, a0, 0.0);
    const auto result = run(problem, tight(IntegratorKind::petsc, 1e-7, 1e-9), initial, end_time);
    const auto exact = kelvin_exact(grid, shear_rate, diffusivity, kx, ky0, c0, a0, end_time);
    spacing.push_back(grid.dx());
    error.push_back(max_difference(result.field, exact));
    std::printf("[kelvin %dx%d] max error %.3e (amplitude now %.3e), steps %ld\n", n, n, error.back(),
                a0 * std::exp(-diffusivity * (kx * kx + ky0 * ky0) * end_time), result.statistics.steps);
  }
  const double order = fitted_order(spacing, error);
  std::printf("[kelvin] observed order %.2f\n", order);
  EXPECT_LT(error[2], kelvin_max_error_64);
  EXPECT_GE(order, kelvin_min_order);
}

}  // namespace
}  // namespace granmix::continuum
