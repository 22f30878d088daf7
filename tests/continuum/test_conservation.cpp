// Conservation, boundedness, agreement of the three integrators, and the special cases of the
// sheared cell: γ̇ = 0 is plain periodic; a horizontal stripe is unchanged by shear and equals 1D.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "continuum_test_support.hpp"

namespace granmix::continuum {
namespace {

using namespace testing;

// Every face flux is applied with opposite signs, the remap preserves row sums and the linear solves
// are exact (LU), so the mass moves only by round-off: ~1e-16 per operation, a few hundred steps.
constexpr double mass_relative_tolerance = 1e-12;
// TVD limiters keep c in [0, 1]; for the time integration the bound holds exactly for backward
// Euler and approximately for higher-order methods; 1e-10 is the bound.
constexpr double bound_tolerance = 1e-10;

struct ShearedDisc {
  CellGrid grid{24, 24, 1.0, 1.0};
  TransportProblem problem() const {
    auto p = TransportProblem::uniform(grid, 1.0, 2e-4);
    p.reconstruction = Reconstruction::monotonized_central;
    return p;
  }
  // A sharp red disc sitting on the sheared boundary, so it is cut and remapped at every step.
  std::vector<double> initial() const { return red_disc(grid, 0.3, 0.02, 0.2); }
};

TEST(Conservation, MassConservedOverLongShearedRunForEveryIntegrator) {
  const ShearedDisc setup;
  const auto initial = setup.initial();
  const double mass0 = total_mass(setup.grid, initial);
  const double strain = 10.0;  // ten passes of the image across the sheared boundary
  for (auto kind : {IntegratorKind::petsc, IntegratorKind::cvode, IntegratorKind::arkode}) {
    const auto result = run(setup.problem(), tight(kind, 1e-5, 1e-8), initial, strain);  // conservation does not depend on the tolerance
    const double drift = std::abs(total_mass(setup.grid, result.field) - mass0) / mass0;
    std::printf("[mass %s] relative drift %.3e after %ld steps\n", to_string(kind).c_str(), drift,
                result.statistics.steps);
    EXPECT_LE(drift, mass_relative_tolerance) << to_string(kind);
  }
}

TEST(Conservation, LimitersKeepConcentrationInUnitInterval) {
  const ShearedDisc setup;
  for (auto scheme : {Reconstruction::minmod, Reconstruction::van_leer, Reconstruction::monotonized_central}) {
    for (auto kind : {IntegratorKind::petsc, IntegratorKind::arkode}) {
      if (kind == IntegratorKind::arkode && scheme != Reconstruction::monotonized_central) continue;
      auto problem = setup.problem();
      problem.reconstruction = scheme;
      auto settings = tight(kind, 1e-5, 1e-8);
      const auto result = run(problem, settings, setup.initial(), 2.0);
      const auto [low, high] = std::minmax_element(result.field.begin(), result.field.end());
      std::printf("[bounds %s %s] c_min %.3e, c_max - 1 %.3e\n", to_string(scheme).c_str(), to_string(kind).c_str(),
                  *low, *high - 1.0);
      EXPECT_GE(*low, -bound_tolerance) << to_string(scheme) << " " << to_string(kind);
      EXPECT_LE(*high, 1.0 + bound_tolerance) << to_string(scheme) << " " << to_string(kind);
    }
  }
}

// Local error control bounds each step's error by ~rtol; the global error of these runs (10³ steps)
// is then up to ~10³ rtol. Observed differences are 6e-7..1.1e-6 at rtol 1e-8 (16² grid), so the bound
// is 1e-5, while a wrong splitting or time dependence (e.g. the shift evaluated at the step start)
// gives differences of 1e-3.
constexpr double agreement_rtol = 1e-8, agreement_atol = 1e-10;
constexpr double agreement_tolerance = 1e-5;

TEST(Integrators, PetscCvodeArkodeAgreeOnShearedProblem) {
  const CellGrid grid{16, 16, 1.0, 1.0};
  auto problem = TransportProblem::uniform(grid, 1.0, 2e-3);
  const auto initial = red_disc(grid, 0.5, 0.1, 0.25);
  const double end_time = 1.37;  // fractional Lees–Edwards offset
  const auto petsc = run(problem, tight(IntegratorKind::petsc, agreement_rtol, agreement_atol), initial, end_time);
  auto bdf_settings = tight(IntegratorKind::petsc, agreement_rtol, agreement_atol);
  bdf_settings.petsc_ts_type = "bdf";
  const auto petsc_bdf = run(problem, bdf_settings, initial, end_time);
  const auto cvode = run(problem, tight(IntegratorKind::cvode, agreement_rtol, agreement_atol), initial, end_time);
  const auto arkode = run(problem, tight(IntegratorKind::arkode, agreement_rtol, agreement_atol), initial, end_time);
  const double d_cvode = max_difference(petsc.field, cvode.field);
  const double d_arkode = max_difference(petsc.field, arkode.field);
  const double d_bdf = max_difference(petsc.field, petsc_bdf.field);
  std::printf("[agree] |petsc-cvode| %.3e, |petsc-arkode| %.3e, |arkimex-bdf| %.3e; steps %ld %ld %ld %ld\n", d_cvode,
              d_arkode, d_bdf, petsc.statistics.steps, cvode.statistics.steps, arkode.statistics.steps,
              petsc_bdf.statistics.steps);
  EXPECT_LT(d_cvode, agreement_tolerance);
  EXPECT_LT(d_arkode, agreement_tolerance);
  EXPECT_LT(d_bdf, agreement_tolerance);
}

// Identical arithmetic up to the order of sums in norms and LU: round-off, far below any physics.
constexpr double identical_tolerance = 1e-12;

TEST(SpecialCases, ZeroShearIsPlainPeriodic) {
  // With γ̇ = 0 the Lees–Edwards images coincide with plain periodic ones: a Fourier mode is an
  // eigenvector of the discrete operator and decays at exactly the discrete rate
  // λ = −D[(2 − 2cos k_x dx)/dx² + (2 − 2cos k_y dy)/dy²].
  const CellGrid grid{16, 20, 1.0, 1.25};
  const double diffusivity = 0.01, end_time = 1.0;
  const double kx = two_pi / grid.width, ky = 2 * two_pi / grid.height;
  auto problem = TransportProblem::uniform(grid, 0.0, diffusivity);
  const auto mode = [&](double amplitude) {
    return sample(grid, [&](double x, double y) { return 0.5 + amplitude * std::cos(kx * x + ky * y); });
  };
  const double rate = -diffusivity * ((2 - 2 * std::cos(kx * grid.dx())) / (grid.dx() * grid.dx()) +
                                      (2 - 2 * std::cos(ky * grid.dy())) / (grid.dy() * grid.dy()));
  const auto result = run(problem, tight(IntegratorKind::petsc, 1e-11, 1e-13), mode(0.3), end_time);
  const double error = max_difference(result.field, mode(0.3 * std::exp(rate * end_time)));
  std::printf("[zero shear] max deviation from the discrete periodic mode %.3e\n", error);
  constexpr double time_integration_tolerance = 1e-8;  // rtol 1e-11 over ~100 steps
  EXPECT_LT(error, time_integration_tolerance);
}

TEST(SpecialCases, HorizontalStripeUnchangedByShearAndEqualToOneDimensional) {
  const int ny = 64;
  const CellGrid grid_2d{8, ny, 1.0, 1.0}, grid_1d{1, ny, 1.0, 1.0};
  const double diffusivity = 5e-3, end_time = 3.3;
  const auto settings = tight(IntegratorKind::petsc, 1e-8, 1e-10);
  const auto sheared = run(TransportProblem::uniform(grid_2d, 1.0, diffusivity), settings, red_lower_half(grid_2d), end_time);
  const auto still = run(TransportProblem::uniform(grid_2d, 0.0, diffusivity), settings, red_lower_half(grid_2d), end_time);
  const auto one_d = run(TransportProblem::uniform(grid_1d, 0.0, diffusivity), settings, red_lower_half(grid_1d), end_time);
  double to_1d = 0, to_still = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < grid_2d.nx; ++i) {
      to_1d = std::max(to_1d, std::abs(sheared.field[j * grid_2d.nx + i] - one_d.field[j]));
      to_still = std::max(to_still, std::abs(sheared.field[j * grid_2d.nx + i] - still.field[j * grid_2d.nx + i]));
    }
  std::printf("[stripe] |sheared 2D - 1D| %.3e, |sheared - unsheared| %.3e\n", to_1d, to_still);
  EXPECT_LT(to_1d, identical_tolerance);
  EXPECT_LT(to_still, identical_tolerance);
}

}  // namespace
}  // namespace granmix::continuum
