// Manufactured solutions with variable D(y): observed spatial order over 4 grids (1D periodic and 2D
// with advection, anisotropic D and walls) and temporal order of fixed-step runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using namespace testing;

// Second-order schemes must show ≥ 1.9 over 4 grids (issue 4). Upwind advection is first order.
constexpr double min_second_order = 1.9;
constexpr double min_upwind_order = 0.9;
// Tolerances small enough that the time error is < 1% of the spatial error on the finest grid.
constexpr double spatial_rtol = 1e-10, spatial_atol = 1e-12;

// 1D: c = 1/2 + a e^{−t} cos(k y), D(y) = D0 (1 + ½ sin(k y)), periodic (Lees–Edwards with nx = 1).
struct OneDimensionalSolution {
  double length = 1.0, d0 = 0.02, a = 0.3;
  double k() const { return two_pi / length; }
  double diffusivity(double y) const { return d0 * (1.0 + 0.5 * std::sin(k() * y)); }
  // Source s = ∂c/∂t − ∂y(D ∂c/∂y).
  double source(double y, double t) const {
    const double e = a * std::exp(-t), kk = k();
    const double c_t = -e * std::cos(kk * y);
    const double c_y = -e * kk * std::sin(kk * y), c_yy = -e * kk * kk * std::cos(kk * y);
    const double d_y = d0 * 0.5 * kk * std::cos(kk * y);
    return c_t - (d_y * c_y + diffusivity(y) * c_yy);
  }
  // Exact cell averages on the grid.
  std::vector<double> cell_averages(const CellGrid& grid, double t) const {
    const double factor = sinc(0.5 * k() * grid.dy());
    return sample(grid, [&](double, double y) { return 0.5 + a * std::exp(-t) * std::cos(k() * y) * factor; });
  }
  TransportProblem problem(const CellGrid& grid) const {
    auto p = TransportProblem::uniform(grid, 0.0, d0);
    for (int j = 0; j < grid.ny; ++j) p.diffusivity_yy[j] = p.diffusivity_xx[j] = diffusivity(grid.y_center(j));
    p.source = [*this](double, double y, double t) { return source(y, t); };
    return p;
  }
};

TEST(ManufacturedSolution, OneDimensionalVariableDiffusivityIsSecondOrder) {
  const OneDimensionalSolution mms;
  const double end_time = 0.5;
  const auto [spacing, error, order] = refine(
      {16, 32, 64, 128},
      [&](int n) {
        return CellGrid{1, n, 1.0, mms.length};
      },
      [&](const CellGrid& grid) { return mms.problem(grid); },
      [&](const CellGrid& grid, double t) { return mms.cell_averages(grid, t); },
      tight(IntegratorKind::petsc, spatial_rtol, spatial_atol), end_time);
  std::printf("[mms 1D] rms errors %.3e %.3e %.3e %.3e, order %.3f\n", error[0], error[1], error[2], error[3], order);
  EXPECT_GE(order, min_second_order);
}

// 2D: c = 1/2 + a e^{−t} sin(k_x x) cos(π y/L_y) with walls (∂c/∂y = 0 there), shear u = γ̇(y − L_y/2),
// D_yy(y) = D0 (1 + ½ cos(π y/L_y)), D_xx = 2 D0 (anisotropic).
struct TwoDimensionalSolution {
  double width = 1.0, height = 1.0, d0 = 0.01, a = 0.25, shear_rate = 0.5;
  double kx() const { return two_pi / width; }
  double ky() const { return std::numbers::pi / height; }
  double dyy(double y) const { return d0 * (1.0 + 0.5 * std::cos(ky() * y)); }
  double dxx() const { return 2.0 * d0; }
  double source(double x, double y, double t) const {
    const double e = a * std::exp(-t);
    const double sx = std::sin(kx() * x), cx = std::cos(kx() * x), cy = std::cos(ky() * y), sy = std::sin(ky() * y);
    const double c_t = -e * sx * cy;
    const double c_x = e * kx() * cx * cy, c_xx = -e * kx() * kx() * sx * cy;
    const double c_y = -e * ky() * sx * sy, c_yy = -e * ky() * ky() * sx * cy;
    const double dyy_y = -d0 * 0.5 * ky() * sy;
    const double u = shear_rate * (y - 0.5 * height);
    return c_t + u * c_x - dxx() * c_xx - (dyy_y * c_y + dyy(y) * c_yy);
  }
  std::vector<double> cell_averages(const CellGrid& grid, double t) const {
    const double factor = sinc(0.5 * kx() * grid.dx()) * sinc(0.5 * ky() * grid.dy());
    return sample(grid, [&](double x, double y) {
      return 0.5 + a * std::exp(-t) * std::sin(kx() * x) * std::cos(ky() * y) * factor;
    });
  }
  TransportProblem problem(const CellGrid& grid, Reconstruction scheme) const {
    auto p = TransportProblem::uniform(grid, shear_rate, d0);
    p.y_boundary = YBoundary::walls;
    p.reconstruction = scheme;
    for (int j = 0; j < grid.ny; ++j) {
      p.diffusivity_yy[j] = dyy(grid.y_center(j));
      p.diffusivity_xx[j] = dxx();
    }
    p.source = [*this](double x, double y, double t) { return source(x, y, t); };
    return p;
  }
};

TEST(ManufacturedSolution, TwoDimensionalAdvectionDiffusionOrders) {
  const TwoDimensionalSolution mms;
  const double end_time = 0.25;
  for (auto scheme : {Reconstruction::upwind, Reconstruction::minmod, Reconstruction::van_leer,
                      Reconstruction::monotonized_central}) {
    const auto [spacing, error, order] = refine(
        {12, 24, 48, 96},
        [&](int n) {
          return CellGrid{n, n, mms.width, mms.height};
        },
        [&](const CellGrid& grid) { return mms.problem(grid, scheme); },
        [&](const CellGrid& grid, double t) { return mms.cell_averages(grid, t); },
        tight(IntegratorKind::petsc, 1e-9, 1e-11), end_time);
    std::printf("[mms 2D %s] rms errors %.3e %.3e %.3e %.3e, order %.3f\n", to_string(scheme).c_str(), error[0],
                error[1], error[2], error[3], order);
    EXPECT_GE(order, scheme == Reconstruction::upwind ? min_upwind_order : min_second_order) << to_string(scheme);
  }
}

// Temporal order: fixed steps T/n against a reference with the same grid and adaptive rtol 1e-12, so
// the difference is the time error alone. Expected orders: backward Euler 1, PETSc BDF (default order 2)
// 2, PETSc ARKIMEX 3 (default ARKIMEX3) 3. ARKODE's default ImEx pair ARK4(3)6L is fourth order but has
// stage order 2, and on this stiff, time-forced problem its observed order reduces to ≈ 3 (errors
// 1.5e-5, 8.4e-7, 2.7e-7, 1.8e-8 for 10..80 steps; the sequence is irregular), so 3 is asserted for it.
// The margins (0.15) cover the pre-asymptotic first refinement and BDF's lower-order start-up steps.
constexpr double temporal_order_margin = 0.15;

TEST(ManufacturedSolution, TemporalOrderOfFixedStepIntegrators) {
  const OneDimensionalSolution mms;
  const CellGrid grid{1, 64, 1.0, mms.length};
  const double end_time = 0.5;
  const auto problem = mms.problem(grid);
  const auto initial = mms.cell_averages(grid, 0.0);
  const auto reference = run(problem, tight(IntegratorKind::arkode, 1e-12, 1e-14), initial, end_time).field;
  struct Case {
    IntegratorKind kind;
    const char* ts_type;
    double expected_order;
    std::vector<int> steps;
  };
  const std::vector<Case> cases = {{IntegratorKind::petsc, "beuler", 1.0, {20, 40, 80, 160}},
                                   {IntegratorKind::petsc, "bdf", 2.0, {20, 40, 80, 160}},
                                   {IntegratorKind::petsc, "arkimex", 3.0, {10, 20, 40, 80}},
                                   {IntegratorKind::arkode, "", 3.0, {10, 20, 40, 80}}};
  for (const auto& c : cases) {
    std::vector<double> spacing, error;
    for (int n : c.steps) {
      IntegratorSettings settings = tight(c.kind, 1e-12, 1e-14);
      settings.fixed_step = end_time / n;
      if (c.kind == IntegratorKind::petsc) settings.petsc_ts_type = c.ts_type;
      const auto result = run(problem, settings, initial, end_time);
      spacing.push_back(settings.fixed_step);
      error.push_back(max_difference(result.field, reference));
    }
    const double order = fitted_order(spacing, error);
    std::printf("[temporal %s %s] errors %.3e %.3e %.3e %.3e, order %.3f\n", to_string(c.kind).c_str(), c.ts_type,
                error[0], error[1], error[2], error[3], order);
    EXPECT_GE(order, c.expected_order - temporal_order_margin) << to_string(c.kind) << " " << c.ts_type;
  }
}

}  // namespace
}  // namespace granmix::continuum
