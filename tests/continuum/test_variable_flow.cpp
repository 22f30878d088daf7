// The conservative tracer equation in a flow of non-uniform packing fraction φ(y) and velocity u_x(y)
// (issue 10): ∂(φc)/∂t + ∇·(φcu) = ∇·(φD∇c). Uniform c stays uniform, the φ-weighted mass is
// conserved, manufactured solutions converge at second order, and the moments of a band of red grains
// follow the Itô drift (1/φ)∂y(φD) and the variance 2Dt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "continuum/mixing_run.hpp"
#include "continuum/transport_operator.hpp"
#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using namespace testing;

// Strongly varying flow profiles on [0, L): φ in [0.3, 0.95], D_yy in [0.1, 1.9] D0, and u_x with a
// sinusoidal deviation of 0.4 γ̇ L from the mean shear (u_x − γ̇y periodic, as Lees–Edwards requires).
struct VariableFlow {
  double length = 1.0, d0 = 2e-3, shear_rate = 1.0;
  double k() const { return two_pi / length; }
  double phi(double y) const { return 0.3 + 0.65 * std::pow(std::sin(1.5 * k() * y + 0.3), 2); }
  double dyy(double y) const { return d0 * (1.0 + 0.9 * std::sin(2.0 * k() * y)); }
  double u(double y) const {
    return shear_rate * (y - 0.5 * length) + 0.4 * shear_rate * length * std::sin(k() * y);
  }
  TransportProblem problem(const CellGrid& grid) const {
    auto p = TransportProblem::uniform(grid, shear_rate, d0);
    p.packing_fraction.resize(grid.ny);
    p.velocity_x.resize(grid.ny);
    for (int j = 0; j < grid.ny; ++j) {
      const double y = grid.y_center(j);
      p.packing_fraction[j] = phi(y);
      p.diffusivity_yy[j] = dyy(y);
      p.diffusivity_xx[j] = 2.0 * dyy(y);
      p.velocity_x[j] = u(y);
    }
    return p;
  }
};

// A uniform c is an exact steady state of the conservative equation for any φ, D, u: every face
// difference vanishes. The only possible departures are the round-off of the Lees–Edwards remap of a
// constant row (f c + (1 − f) c may differ from c by an ulp) times the diffusion rate; observed 0 in
// every case (printed). 1e-13 relative is the round-off bound; a source of c (e.g. a term
// (D/φ)φ'·∂c with a one-sided φ') would show at O(1e-3).
constexpr double uniform_relative_tolerance = 1e-13;

double max_relative_departure(const std::vector<double>& field, double value) {
  double worst = 0.0;
  for (double c : field) worst = std::max(worst, std::abs(c - value) / value);
  return worst;
}

TEST(VariableFlow, UniformConcentrationStaysUniform) {
  const VariableFlow flow;
  const double c0 = 0.3712345;
  struct Case {
    const char* name;
    CellGrid grid;
    YBoundary boundary;
    IntegratorKind kind;
  };
  const std::vector<Case> cases = {
      {"1D lees-edwards petsc", {1, 64, 1.0, 1.0}, YBoundary::lees_edwards, IntegratorKind::petsc},
      {"1D walls cvode", {1, 64, 1.0, 1.0}, YBoundary::walls, IntegratorKind::cvode},
      {"2D lees-edwards petsc", {16, 24, 1.0, 1.0}, YBoundary::lees_edwards, IntegratorKind::petsc},
      {"2D lees-edwards cvode", {16, 24, 1.0, 1.0}, YBoundary::lees_edwards, IntegratorKind::cvode},
      {"2D lees-edwards arkode", {16, 24, 1.0, 1.0}, YBoundary::lees_edwards, IntegratorKind::arkode},
      {"2D walls petsc", {16, 24, 1.0, 1.0}, YBoundary::walls, IntegratorKind::petsc}};
  for (const auto& c : cases) {
    auto problem = flow.problem(c.grid);
    problem.y_boundary = c.boundary;
    const std::vector<double> initial(c.grid.cells(), c0);
    const double end_time = 1.37;  // fractional Lees–Edwards offset: the remap interpolates
    const auto result = run(problem, tight(c.kind, 1e-8, 1e-10), initial, end_time);
    const double departure = max_relative_departure(result.field, c0);
    std::printf("[uniform %s] max |c - c0|/c0 %.3e after %ld steps\n", c.name, departure,
                result.statistics.steps);
    EXPECT_LE(departure, uniform_relative_tolerance) << c.name;
  }
}

// As test_conservation.cpp: face fluxes of φc cancel pairwise, the remap preserves row sums, linear
// solves are exact, so Σ φ_j c_ij moves by round-off only (observed ≤ 3.6e-16, printed). The unweighted
// Σ c is not conserved in a flow of variable φ (observed 4.2e-2): asserting it moves shows that the
// test tells the two apart.
constexpr double mass_relative_tolerance = 1e-12;
constexpr double unweighted_mass_change_minimum = 1e-4;

TEST(VariableFlow, PackingWeightedMassIsConserved) {
  const VariableFlow flow;
  const CellGrid grid{24, 24, 1.0, 1.0};
  const auto problem = flow.problem(grid);
  const auto initial = red_disc(grid, 0.3, 0.02, 0.2);  // cut by the sheared boundary
  const double mass0 = total_mass(problem, initial), plain0 = total_mass(grid, initial);
  const double end_time = 3.0;
  for (auto kind : {IntegratorKind::petsc, IntegratorKind::cvode, IntegratorKind::arkode}) {
    const auto result = run(problem, tight(kind, 1e-5, 1e-8), initial, end_time);
    const double drift = std::abs(total_mass(problem, result.field) - mass0) / mass0;
    const double plain_change = std::abs(total_mass(grid, result.field) - plain0) / plain0;
    std::printf("[phi mass %s] weighted drift %.3e, unweighted change %.3e, %ld steps\n",
                to_string(kind).c_str(), drift, plain_change, result.statistics.steps);
    EXPECT_LE(drift, mass_relative_tolerance) << to_string(kind);
    EXPECT_GE(plain_change, unweighted_mass_change_minimum) << to_string(kind);
  }
}

// The Jacobian the implicit solvers use must be the derivative of evaluate() and conservative with the
// weights φ_row (Σ_row φ_row J_row,col = 0), else Newton updates move the φ-weighted mass. Upwind on a
// 2D sheared grid at a fractional Lees–Edwards offset: both groups are affine in c, so a unit
// perturbation gives the exact column; entries are O(D/dy² + u/dx) ~ 10², so round-off is ~1e-13.
constexpr double jacobian_tolerance = 1e-10;

TEST(VariableFlow, JacobianIsExactAndPhiWeightedConservative) {
  const VariableFlow flow;
  const CellGrid grid{6, 8, 1.0, 1.0};
  auto problem = flow.problem(grid);
  problem.reconstruction = Reconstruction::upwind;
  const TransportOperator op(problem);
  const double time = 0.37;  // offset 0.37 L_x: 2.22 cells
  const std::size_t nx = grid.nx, ny = grid.ny, cells = grid.cells();
  const auto pad = [&](const std::vector<double>& c) {
    std::vector<double> padded((ny + 2) * nx);
    std::copy(c.begin(), c.end(), padded.begin() + nx);
    std::copy(c.end() - nx, c.end(), padded.begin());
    std::copy(c.begin(), c.begin() + nx, padded.end() - nx);
    return padded;
  };
  const auto tendency = [&](const std::vector<double>& c) {
    auto padded = pad(c);
    op.fill_lees_edwards_ghosts(time, padded, 0, grid.ny);
    std::vector<double> out(cells);
    op.evaluate(TermGroup::all, time, padded, 0, grid.ny, out);
    return out;
  };
  const auto state = red_disc(grid, 0.4, 0.1, 0.3);
  std::vector<MatrixEntry> entries;
  op.jacobian(TermGroup::all, time, pad(state), 0, grid.ny, entries);
  std::vector<double> dense(cells * cells, 0.0);
  for (const auto& e : entries) dense[e.row * cells + e.column] += e.value;
  const auto base = tendency(state);
  double worst = 0.0, worst_column_sum = 0.0;
  for (std::size_t k = 0; k < cells; ++k) {
    auto perturbed = state;
    perturbed[k] += 1.0;
    const auto shifted = tendency(perturbed);
    double column_sum = 0.0;
    for (std::size_t r = 0; r < cells; ++r) {
      worst = std::max(worst, std::abs((shifted[r] - base[r]) - dense[r * cells + k]));
      column_sum += problem.packing(static_cast<int>(r / nx)) * dense[r * cells + k];
    }
    worst_column_sum = std::max(worst_column_sum, std::abs(column_sum));
  }
  std::printf("[jacobian] max |J - finite difference| %.3e, max |sum_row phi J| %.3e\n", worst,
              worst_column_sum);
  EXPECT_LE(worst, jacobian_tolerance);
  EXPECT_LE(worst_column_sum, jacobian_tolerance);
}

TEST(VariableFlow, DefaultProfilesAreBitIdenticalToExplicitOnes) {
  // Explicit φ = 1 and u_x = γ̇(y − L_y/2) must reproduce the empty-profile run exactly (the new code
  // multiplies and divides by 1.0 only), so the uniform-density results of every other test stand.
  const CellGrid grid{12, 16, 1.0, 1.0};
  auto plain = TransportProblem::uniform(grid, 1.0, 3e-3);
  auto explicit_profiles = plain;
  explicit_profiles.packing_fraction.assign(grid.ny, 1.0);
  for (int j = 0; j < grid.ny; ++j) explicit_profiles.velocity_x.push_back(plain.velocity(j));
  const auto initial = red_disc(grid, 0.5, 0.1, 0.25);
  const auto a = run(plain, tight(IntegratorKind::petsc, 1e-7, 1e-9), initial, 0.77);
  const auto b = run(explicit_profiles, tight(IntegratorKind::petsc, 1e-7, 1e-9), initial, 0.77);
  EXPECT_EQ(a.field, b.field);
  EXPECT_EQ(a.statistics.steps, b.statistics.steps);
}

TEST(VariableFlow, ProfilesAreValidated) {
  const CellGrid grid{1, 8, 1.0, 1.0};
  const auto base = TransportProblem::uniform(grid, 1.0, 1e-3);
  const auto message = [&](auto change) { return validation_message(base, change); };
  EXPECT_NE(message([](auto& p) { p.packing_fraction.assign(7, 0.5); }).find("packing_fraction has 7 values"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.packing_fraction.assign(8, 1.2); }).find("(0, 1]"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.packing_fraction.assign(8, 0.0); }).find("packing_fraction value 0"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.velocity_x.assign(8, std::nan("")); }).find("velocity_x value"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.velocity_x.assign(3, 0.0); }).find("velocity_x has 3 values"),
            std::string::npos);
  EXPECT_EQ(message([](auto& p) { p.packing_fraction.assign(8, 1.0); }), "");
}

// ---- manufactured solutions ----------------------------------------------------------------------

// Second order: the observed order over 4 grids (3 refinements) must lie in [1.8, 2.2]; the
// asymptotic range of the two-point flux with harmonic face coefficients and cell-centre sources.
constexpr double order_low = 1.8, order_high = 2.2;
// 2D with MUSCL advection: at least second order (MC superconverges on smooth data, cf.
// test_manufactured.cpp: 2.5), as test_manufactured.cpp's bound.
constexpr double min_second_order = 1.9;
constexpr double mms_rtol = 1e-10, mms_atol = 1e-12;  // time error < 1% of the finest spatial error

// 1D periodic: c = 1/2 + a e^{−t} cos(ky), φ = φ0 + φ1 sin(ky + 0.5), D = D0(1 + ½ cos ky).
// Source s = ∂c/∂t − (1/φ) ∂y(φ D ∂c/∂y) = c_t − [(φ'/φ) D c_y + D' c_y + D c_yy]; the (φ'/φ) D c_y
// term is what the non-conservative form misses.
struct OneDimensionalPhiSolution {
  double length = 1.0, d0 = 0.02, a = 0.3, phi0 = 0.6, phi1 = 0.3;
  double k() const { return two_pi / length; }
  double phi(double y) const { return phi0 + phi1 * std::sin(k() * y + 0.5); }
  double phi_y(double y) const { return phi1 * k() * std::cos(k() * y + 0.5); }
  double diffusivity(double y) const { return d0 * (1.0 + 0.5 * std::cos(k() * y)); }
  double diffusivity_y(double y) const { return -d0 * 0.5 * k() * std::sin(k() * y); }
  double source(double y, double t) const {
    const double e = a * std::exp(-t), kk = k();
    const double c_t = -e * std::cos(kk * y), c_y = -e * kk * std::sin(kk * y),
                 c_yy = -e * kk * kk * std::cos(kk * y);
    return c_t -
           ((phi_y(y) / phi(y)) * diffusivity(y) * c_y + diffusivity_y(y) * c_y + diffusivity(y) * c_yy);
  }
  std::vector<double> cell_averages(const CellGrid& grid, double t) const {
    const double factor = sinc(0.5 * k() * grid.dy());
    return sample(grid,
                  [&](double, double y) { return 0.5 + a * std::exp(-t) * std::cos(k() * y) * factor; });
  }
  TransportProblem problem(const CellGrid& grid) const {
    auto p = TransportProblem::uniform(grid, 0.0, d0);
    p.packing_fraction.resize(grid.ny);
    for (int j = 0; j < grid.ny; ++j) {
      const double y = grid.y_center(j);
      p.diffusivity_yy[j] = p.diffusivity_xx[j] = diffusivity(y);
      p.packing_fraction[j] = phi(y);
    }
    p.source = [*this](double, double y, double t) { return source(y, t); };
    return p;
  }
};

TEST(VariableFlowManufactured, OneDimensionalVariablePackingIsSecondOrder) {
  const OneDimensionalPhiSolution mms;
  const double end_time = 0.5;
  const auto [spacing, error, order] = refine(
      {16, 32, 64, 128},
      [&](int n) {
        return CellGrid{1, n, 1.0, mms.length};
      },
      [&](const CellGrid& grid) { return mms.problem(grid); },
      [&](const CellGrid& grid, double t) { return mms.cell_averages(grid, t); },
      tight(IntegratorKind::petsc, mms_rtol, mms_atol), end_time);
  std::printf("[mms phi 1D] rms errors %.3e %.3e %.3e %.3e, order %.3f\n", error[0], error[1], error[2],
              error[3], order);
  EXPECT_GE(order, order_low);
  EXPECT_LE(order, order_high);
}

// 2D with walls: c = 1/2 + a e^{−t} sin(k_x x) cos(π y/L_y) (∂c/∂y = 0 at the walls),
// φ = 0.65 + 0.25 cos(π y/L_y), D_yy = D0(1 + ½ sin(π y/L_y)), D_xx = 2 D0 (1 + ½ cos(π y/L_y)),
// u_x = γ̇(y − L_y/2) + U1 sin(2π y/L_y) (a non-linear profile). Source
// s = c_t + u c_x − D_xx c_xx − [(φ'/φ) D_yy c_y + D_yy' c_y + D_yy c_yy].
struct TwoDimensionalPhiSolution {
  double width = 1.0, height = 1.0, d0 = 0.01, a = 0.25, shear_rate = 0.5, u1 = 0.2;
  double kx() const { return two_pi / width; }
  double ky() const { return std::numbers::pi / height; }
  double phi(double y) const { return 0.65 + 0.25 * std::cos(ky() * y); }
  double phi_y(double y) const { return -0.25 * ky() * std::sin(ky() * y); }
  double dyy(double y) const { return d0 * (1.0 + 0.5 * std::sin(ky() * y)); }
  double dyy_y(double y) const { return d0 * 0.5 * ky() * std::cos(ky() * y); }
  double dxx(double y) const { return 2.0 * d0 * (1.0 + 0.5 * std::cos(ky() * y)); }
  double u(double y) const { return shear_rate * (y - 0.5 * height) + u1 * std::sin(2.0 * ky() * y); }
  double source(double x, double y, double t) const {
    const double e = a * std::exp(-t);
    const double sx = std::sin(kx() * x), cx = std::cos(kx() * x), cy = std::cos(ky() * y),
                 sy = std::sin(ky() * y);
    const double c_t = -e * sx * cy;
    const double c_x = e * kx() * cx * cy, c_xx = -e * kx() * kx() * sx * cy;
    const double c_y = -e * ky() * sx * sy, c_yy = -e * ky() * ky() * sx * cy;
    return c_t + u(y) * c_x - dxx(y) * c_xx -
           ((phi_y(y) / phi(y)) * dyy(y) * c_y + dyy_y(y) * c_y + dyy(y) * c_yy);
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
      const double y = grid.y_center(j);
      p.diffusivity_yy[j] = dyy(y);
      p.diffusivity_xx[j] = dxx(y);
      p.packing_fraction.push_back(phi(y));
      p.velocity_x.push_back(u(y));
    }
    p.source = [*this](double x, double y, double t) { return source(x, y, t); };
    return p;
  }
};

TEST(VariableFlowManufactured, TwoDimensionalVariablePackingAndVelocityIsSecondOrder) {
  const TwoDimensionalPhiSolution mms;
  const double end_time = 0.25;
  for (auto scheme : {Reconstruction::minmod, Reconstruction::monotonized_central}) {
    const auto [spacing, error, order] = refine(
        {12, 24, 48, 96},
        [&](int n) {
          return CellGrid{n, n, mms.width, mms.height};
        },
        [&](const CellGrid& grid) { return mms.problem(grid, scheme); },
        [&](const CellGrid& grid, double t) { return mms.cell_averages(grid, t); },
        tight(IntegratorKind::petsc, 1e-9, 1e-11), end_time);
    std::printf("[mms phi 2D %s] rms errors %.3e %.3e %.3e %.3e, order %.3f\n", to_string(scheme).c_str(),
                error[0], error[1], error[2], error[3], order);
    EXPECT_GE(order, min_second_order) << to_string(scheme);
  }
}

// ---- propagators: moments of a band of red grains --------------------------------------------------

// A band of width w at y0 = L/2 between walls at 0 and L = 1, 1D, run by run_mixing (I = 1, so strain
// = time). Walls are 10σ away at the last record (σ² = 2D0 t = 2.5e-3), so their effect on the moments
// is ~exp(−50): the band sees an unbounded domain.
struct BandRun {
  int ny = 400;
  double d0 = 1e-3, width = 0.05, end_time = 1.25, record_every = 0.25;
  MixRunParameters parameters() const {
    MixRunParameters p;
    p.grid = CellGrid{1, ny, 1.0, 1.0};
    p.inertial_number = 1.0;
    p.strain = end_time;
    p.record_every_strain = record_every;
    p.y_boundary = YBoundary::walls;
    p.initial_condition = InitialCondition::band;
    p.band_centres = {0.5};
    p.band_width = width;  // 20 cells, faces at 0.475 and 0.525: the top-hat is exact on the grid
    p.integrator = tight(IntegratorKind::petsc, 1e-10, 1e-13);
    return p;
  }
};

// Constant D: the discrete second moment (c piecewise constant per cell, hence the dy²/12) of the
// three-point Laplacian grows at exactly 2D Σc, and every Runge–Kutta stage preserves a linear
// functional with a constant rate, so variance = w²/12 + 2Dt holds to round-off of the LU solves
// (observed ≤ 4e-15 relative, printed); 1e-11 leaves room while D off by 1e-8 would show.
constexpr double tophat_relative_tolerance = 1e-11;

TEST(Propagator, TopHatVarianceGrowsAsTwoDt) {
  const BandRun band;
  const std::vector<double> d(band.ny, band.d0);
  const auto result = run_mixing(band.parameters(), d, MPI_COMM_SELF);
  ASSERT_EQ(result.band_variance.size(), result.strain.size());
  double worst = 0.0, worst_drift = 0.0;
  for (std::size_t r = 0; r < result.strain.size(); ++r) {
    const double t = result.strain[r];
    const double expected = band.width * band.width / 12.0 + 2.0 * band.d0 * t;
    worst = std::max(worst, std::abs(result.band_variance[r][0] - expected) / expected);
    worst_drift = std::max(worst_drift, std::abs(result.band_drift[r][0]));
    EXPECT_NEAR(result.sigma2[r], 2.0 * band.d0 * t, tophat_relative_tolerance * expected);
  }
  std::printf(
      "[top-hat] variance vs w^2/12 + 2Dt: max relative error %.3e; |drift| max %.3e d; "
      "variance at t=%.2f: %.6e\n",
      worst, worst_drift, result.strain.back(), result.band_variance.back()[0]);
  EXPECT_LE(worst, tophat_relative_tolerance);
  EXPECT_LE(worst_drift, tophat_relative_tolerance * band.width);  // symmetric: drift is round-off
  EXPECT_LE(result.mass_relative_drift, 1e-13);
}

// Linear D = D0 (1 + ε (y − y0)/L), φ = 1: the moments of ∂c/∂t = ∂y(D ∂y c) close exactly:
//   d⟨Δy⟩/dt = D' (the Itô drift), d⟨Δy²⟩/dt = 2⟨D⟩ + 2D'⟨Δy⟩, so
//   drift = D' t,   variance = w²/12 + 2 D0 t + D'² t².
// The discrete scheme reproduces them except for the harmonic face mean, which is below the face
// value of D by (D' dy/2)²/D: a relative error ≤ (ε dy/(2L))²/(1 − ε/2)² = 6e-6 here. Bound 3e-5 (5x).
// The D'² t² term is 6e-4 of the variance at the end, 20x the bound, so it is resolved.
constexpr double linear_d_relative_tolerance = 3e-5;

TEST(Propagator, LinearDiffusivityGivesItoDriftAndExactVariance) {
  BandRun band;
  band.width = 0.01;  // 4 cells: a thin band, the propagator of grains starting at y0
  const double epsilon = 1.0, y0 = 0.5, slope = epsilon * band.d0;  // D' [d/t_i] with L = 1
  auto parameters = band.parameters();
  std::vector<double> d(band.ny);
  for (int j = 0; j < band.ny; ++j) d[j] = band.d0 * (1.0 + epsilon * (parameters.grid.y_center(j) - y0));
  const auto result = run_mixing(parameters, d, MPI_COMM_SELF);
  double worst_drift = 0.0, worst_variance = 0.0, worst_variance_without_square = 0.0;
  for (std::size_t r = 1; r < result.strain.size(); ++r) {
    const double t = result.strain[r];
    const double drift = slope * t;
    const double variance = band.width * band.width / 12.0 + 2.0 * band.d0 * t + slope * slope * t * t;
    worst_drift = std::max(worst_drift, std::abs(result.band_drift[r][0] - drift) / drift);
    worst_variance = std::max(worst_variance, std::abs(result.band_variance[r][0] - variance) / variance);
    worst_variance_without_square =
        std::max(worst_variance_without_square,
                 std::abs(result.band_variance[r][0] - (variance - slope * slope * t * t)) / variance);
  }
  std::printf(
      "[linear D] drift vs D't: max rel. error %.3e; variance vs w^2/12 + 2D0 t + D'^2 t^2: %.3e "
      "(without D'^2 t^2: %.3e); drift at t=%.2f: %.6e d\n",
      worst_drift, worst_variance, worst_variance_without_square, result.strain.back(),
      result.band_drift.back()[0]);
  EXPECT_LE(worst_drift, linear_d_relative_tolerance);
  EXPECT_LE(worst_variance, linear_d_relative_tolerance);
  EXPECT_GT(worst_variance_without_square, 10 * linear_d_relative_tolerance);
  EXPECT_LE(result.mass_relative_drift, 1e-13);
}

// Constant D, linear φ = φ0 (1 + β (y − y0)): the tagged density n = φc drifts at (1/φ)∂y(φD) =
// βD0 at y0. Moments of φ ∂c/∂t = ∂y(φD ∂y c) (d⟨Δy⟩/dt = D ∫c ∂yφ / ∫φc = βD0⟨1/(1 + βΔy)⟩, and
// similarly for ⟨Δy²⟩), expanded in β from ⟨Δy⟩(0) = β w²/12 (the φ-weighted top-hat is off-centre):
//   drift(t) − drift(0) = β D0 t [1 + β² D0 t/2] + O(β⁵),
//   variance = w²/12 + 2 D0 t − 2 D0 β² (w²/12 t + D0 t²) + O(β³).
// The leading terms hold to the bracketed corrections (≤ 1.6e-4 and 3e-4 relative here): bound 1e-3.
// With the corrections the remainder is O(β⁴σ⁴) ~ 1e-8 plus the harmonic mean's (β dy/2)² ~ 4e-7:
// bound 1e-5. The non-conservative form (∂c/∂t = ∂y(D∂c/∂y), D constant) gives no drift at all.
constexpr double leading_order_tolerance = 1e-3;
constexpr double corrected_tolerance = 1e-5;

TEST(Propagator, PackingGradientGivesDriftOneOverPhiDerivativeOfPhiD) {
  BandRun band;
  band.width = 0.01;
  const double phi0 = 0.6, beta = 0.5, y0 = 0.5;  // φ in [0.45, 0.75] over the cell
  auto parameters = band.parameters();
  for (int j = 0; j < band.ny; ++j)
    parameters.packing_fraction.push_back(phi0 * (1.0 + beta * (parameters.grid.y_center(j) - y0)));
  const std::vector<double> d(band.ny, band.d0);
  const auto result = run_mixing(parameters, d, MPI_COMM_SELF);
  const double v0 = band.width * band.width / 12.0, b2 = beta * beta;
  double lead_drift = 0, lead_variance = 0, corrected_drift = 0, corrected_variance = 0;
  const double initial_drift = result.band_drift[0][0];
  for (std::size_t r = 1; r < result.strain.size(); ++r) {
    const double t = result.strain[r], variance = result.band_variance[r][0];
    const double drift = result.band_drift[r][0] - initial_drift;
    const double drift_leading = beta * band.d0 * t, variance_leading = v0 + 2.0 * band.d0 * t;
    const double drift_corrected = drift_leading * (1.0 + 0.5 * b2 * band.d0 * t);
    const double variance_corrected = variance_leading - 2.0 * band.d0 * b2 * (v0 * t + band.d0 * t * t);
    lead_drift = std::max(lead_drift, std::abs(drift - drift_leading) / drift_leading);
    lead_variance = std::max(lead_variance, std::abs(variance - variance_leading) / variance_leading);
    corrected_drift = std::max(corrected_drift, std::abs(drift - drift_corrected) / drift_leading);
    corrected_variance =
        std::max(corrected_variance, std::abs(variance - variance_corrected) / variance_leading);
  }
  std::printf(
      "[phi gradient] drift(t) - drift(0) vs (1/phi)(phi D)' t: rel. error %.3e (with O(beta^2) correction "
      "%.3e); variance vs w^2/12 + 2Dt: %.3e (corrected %.3e); drift(0) %.4e d\n",
      lead_drift, corrected_drift, lead_variance, corrected_variance, initial_drift);
  // φ is constant per cell, so the initial offset is β times the cell-centre second moment of the
  // top-hat, β (w² − dy²)/12, up to O(β²w²) ~ 1e-5 relative.
  const double dy = parameters.grid.dy(), initial_offset = beta * (band.width * band.width - dy * dy) / 12.0;
  EXPECT_NEAR(initial_drift, initial_offset, 1e-3 * initial_offset);
  EXPECT_LE(lead_drift, leading_order_tolerance);
  EXPECT_LE(lead_variance, leading_order_tolerance);
  EXPECT_LE(corrected_drift, corrected_tolerance);
  EXPECT_LE(corrected_variance, corrected_tolerance);
  EXPECT_LE(result.mass_relative_drift, 1e-13);
}

TEST(Propagator, BandParametersAreValidated) {
  const auto message = [](auto change) { return validation_message(BandRun{}.parameters(), change); };
  EXPECT_NE(message([](auto& p) { p.band_centres = {0.2, 0.6}; }).find("exactly 1"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.band_centres = {1.0}; }).find("[0, L_y"), std::string::npos);
  EXPECT_NE(message([](auto& p) { p.band_centres = {0.01}; }).find("with walls"), std::string::npos);
  EXPECT_NE(message([](auto& p) {
              p.initial_condition = InitialCondition::stripes;
              p.band_centres = {0.2, 0.1};
            }).find("increasing"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) {
              p.initial_condition = InitialCondition::stripes;
              p.band_centres = {0.2, 0.22};
            }).find("do not overlap"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.initial_condition = InitialCondition::half; }).find("--initial half"),
            std::string::npos);
  EXPECT_NE(message([](auto& p) { p.packing_fraction.assign(p.grid.ny, 1.5); }).find("packing_fraction"),
            std::string::npos);
  EXPECT_EQ(message([](auto&) {}), "");
}

TEST(Propagator, StripesAreExactOverlapsAndPeriodic) {
  // Two bands on a periodic 1D grid, one straddling y = 0: cell averages are the exact overlaps, and
  // the moments at strain 0 are those of the top-hats (drift 0, variance w²/12).
  MixRunParameters p;
  p.grid = CellGrid{1, 40, 1.0, 1.0};
  p.initial_condition = InitialCondition::stripes;
  p.band_centres = {0.0, 0.5};
  p.band_width = 0.1;  // 4 cells each
  const auto c = initial_concentration(p);
  double sum = 0;
  for (double v : c) sum += v;
  EXPECT_NEAR(sum * p.grid.dy(), 0.2, 1e-15);
  EXPECT_NEAR(c[0], 1.0, 1e-14);  // overlap / dy: round-off of the face positions
  EXPECT_NEAR(c[39], 1.0, 1e-14);
  EXPECT_EQ(c[2], 0.0);
  const auto moments = band_moments(p.grid, p.y_boundary, c, {}, p.band_centres);
  for (const auto& m : moments) {
    EXPECT_NEAR(m.drift, 0.0, 1e-15);
    EXPECT_NEAR(m.variance, 0.1 * 0.1 / 12.0, 1e-15);
  }
}

}  // namespace
}  // namespace granmix::continuum
