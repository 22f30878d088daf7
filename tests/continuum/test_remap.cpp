// The Lees–Edwards remap: exact integer shifts, conservation, boundedness, third-order accuracy.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "continuum/shear_remap.hpp"
#include "continuum/transport_operator.hpp"
#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using testing::two_pi;

// Row sums of a remap are sums of the same products in a different order: a few ulps of the sum.
constexpr double row_sum_tolerance = 1e-14;
// Limited reconstructions stay inside the data range; only the last bit of the arithmetic can leave it.
constexpr double bound_tolerance = 1e-15;
// The remap integrates a piecewise-linear reconstruction exactly, so its error for smooth rows is
// O(dx³) (DESIGN.md §3: a second-order boundary flux needs that) except in the cells at extrema, where
// every TVD limiter clips the slope to zero and the error is O(dx²) in a fixed number of cells. So the
// mean absolute error is third order (the maximum error is second order). Observed L1 orders are in
// docs/verification-continuum.md; 2.8 leaves margin below the observed value.
constexpr double min_remap_order = 2.8;

std::vector<double> random_row(int n, unsigned seed) {
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> row(n);
  for (auto& value : row) value = uniform(engine);
  return row;
}

TEST(ShearRemap, IntegerCellShiftIsAnExactPermutation) {
  const int n = 16;
  const double dx = 0.25;
  const auto source = random_row(n, 1);
  std::vector<double> target(n);
  for (int cells : {0, 3, -5, 19, 16}) {
    for (auto scheme : {Reconstruction::upwind, Reconstruction::minmod, Reconstruction::van_leer,
                        Reconstruction::monotonized_central}) {
      remap_row(source, cells * dx, dx, scheme, target);
      for (int i = 0; i < n; ++i) EXPECT_EQ(target[i], source[((i - cells) % n + n) % n]) << cells << " " << i;
    }
  }
}

TEST(ShearRemap, ConservesTheRowSum) {
  const int n = 37;
  const double dx = 1.0 / n;
  const auto source = random_row(n, 2);
  std::vector<double> target(n);
  double source_sum = 0;
  for (double v : source) source_sum += v;
  for (double shift : {0.123, -0.77, 5.4321, 1e-9}) {
    remap_row(source, shift, dx, Reconstruction::monotonized_central, target);
    double target_sum = 0;
    for (double v : target) target_sum += v;
    EXPECT_LE(std::abs(target_sum - source_sum), row_sum_tolerance * source_sum) << shift;
  }
}

TEST(ShearRemap, LimitedRemapIsBounded) {
  const int n = 40;
  const double dx = 1.0;
  std::vector<double> source(n);
  std::mt19937 engine(3);
  for (auto& v : source) v = engine() % 2 == 0 ? 0.0 : 1.0;  // 0/1 steps everywhere
  std::vector<double> target(n);
  for (auto scheme : {Reconstruction::upwind, Reconstruction::minmod, Reconstruction::van_leer,
                      Reconstruction::monotonized_central}) {
    for (double shift : {0.1, 0.5, 0.93, 7.31, -2.6}) {
      remap_row(source, shift, dx, scheme, target);
      for (double v : target) {
        EXPECT_GE(v, -bound_tolerance);
        EXPECT_LE(v, 1.0 + bound_tolerance);
      }
    }
  }
}

TEST(ShearRemap, SmoothRowRemapIsThirdOrder) {
  for (auto scheme : {Reconstruction::van_leer, Reconstruction::monotonized_central}) {
    std::vector<double> spacing, error;
    for (int n : {32, 64, 128}) {
      const double dx = 1.0 / n;
      const double shift = 0.37 * dx + 0.25;  // fractional part 0.37 cell
      std::vector<double> source(n), target(n);
      const double k = two_pi;
      const double average = testing::sinc(0.5 * k * dx);  // cell average of sin(kx) = sin(k x_i) sinc(k dx/2)
      for (int i = 0; i < n; ++i) source[i] = std::sin(k * (i + 0.5) * dx) * average;
      remap_row(source, shift, dx, scheme, target);
      double mean_error = 0;
      for (int i = 0; i < n; ++i)
        mean_error += std::abs(target[i] - std::sin(k * ((i + 0.5) * dx - shift)) * average) / n;
      spacing.push_back(dx);
      error.push_back(mean_error);
    }
    const double order = testing::fitted_order(spacing, error);
    std::printf("[remap %s] mean abs errors %.3e %.3e %.3e, order %.2f\n", to_string(scheme).c_str(), error[0], error[1],
                error[2], order);
    EXPECT_GE(order, min_remap_order) << to_string(scheme);
  }
}

TEST(ShearRemap, GhostRowsAreTheShiftedImages) {
  // Operator level: with Δx = γ̇ L_y t = 3 dx the ghost below row 0 is row ny−1 shifted by −3 cells and
  // the ghost above row ny−1 is row 0 shifted by +3 cells, exactly.
  CellGrid grid{8, 4, 8.0, 2.0};
  auto problem = TransportProblem::uniform(grid, 1.5, 0.1);
  TransportOperator op(problem);
  const double time = 3.0 / (problem.shear_rate * grid.height);  // Δx = 3 = 3 dx
  const auto field = random_row(grid.nx * grid.ny, 4);
  std::vector<double> padded((grid.ny + 2) * grid.nx);
  std::copy(field.begin(), field.end(), padded.begin() + grid.nx);
  std::copy(field.end() - grid.nx, field.end(), padded.begin());
  std::copy(field.begin(), field.begin() + grid.nx, padded.end() - grid.nx);
  op.fill_lees_edwards_ghosts(time, padded, 0, grid.ny);
  for (int i = 0; i < grid.nx; ++i) {
    EXPECT_EQ(padded[i], field[(grid.ny - 1) * grid.nx + (i + 3) % grid.nx]);
    EXPECT_EQ(padded[(grid.ny + 1) * grid.nx + i], field[(i - 3 + grid.nx) % grid.nx]);
  }
}

}  // namespace
}  // namespace granmix::continuum
