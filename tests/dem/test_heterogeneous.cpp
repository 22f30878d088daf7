// The heterogeneous shear cell (issue 10): the modulated body force, the profiles across y with their
// momentum balance, the diffusion conditioned on the starting height, and colourings with stripes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>

#include "dem/body_force.hpp"
#include "dem/local_diffusion_observer.hpp"
#include "dem/mixing_observer.hpp"
#include "dem/profile_observer.hpp"
#include "dem/shear_run.hpp"
#include "test_support.hpp"

using namespace granmix::dem;
using granmix::dem::testing::shared_and_one_thread_summaries;

namespace {

ShearCellParameters modulated_cell(int grains, double modulation) {
  ShearCellParameters params;
  params.grains_x = params.grains_y = grains;
  params.inertial_number = 0.1;
  params.modulation = modulation;
  params.preparation_time = 20.0;
  params.transient_strain = 3.0;
  params.measure_strain = 6.0;
  return params;
}

}  // namespace

// The vectorisable sine agrees with libm: 10^5 points over [0, 2π), and the ends.
TEST(BodyForce, PeriodicSineMatchesLibm) {
  constexpr double tolerance = 4e-16;  // 2 ulp of values ≤ 1
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> theta(0.0, 2.0 * std::numbers::pi);
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const double t = theta(rng);
    worst = std::max(worst, std::abs(periodic_sine(t) - std::sin(t)));
  }
  for (double t : {0.0, 0.25 * std::numbers::pi, 0.5 * std::numbers::pi, std::numbers::pi,
                   1.5 * std::numbers::pi, std::nextafter(2.0 * std::numbers::pi, 0.0)})
    worst = std::max(worst, std::abs(periodic_sine(t) - std::sin(t)));
  EXPECT_LT(worst, tolerance);
}

// G from A: A = φρG L_y/(2πP) with φ L_y = (grain area)/L_x, and the plug bound of the estimate.
TEST(BodyForce, AmplitudeAndPlugBound) {
  const double area = 1234.5, length_x = 39.9, modulation = 0.07;
  const double g = body_force_per_mass(modulation, length_x, area);
  const double phi_times_height = area / length_x;
  EXPECT_NEAR(phi_times_height * g / (2.0 * std::numbers::pi), modulation, 1e-15);
  EXPECT_NEAR(predicted_min_inertial_number(0.1, max_flowing_modulation(0.1)), quasi_static_inertial_number,
              1e-15);
  auto params = modulated_cell(16, 0.1);  // I = 0.1 allows A < 0.0858
  EXPECT_THROW(params.validate(), std::invalid_argument);
  params.allow_plug = 1;
  EXPECT_NO_THROW(params.validate());
  params.modulation = -0.01;
  EXPECT_THROW(params.validate(), std::invalid_argument);
}

// The body force has zero net sum, so without shear the total momentum stays put (to round-off), and
// it pushes the lower half (sin > 0) along +x.
TEST(BodyForce, NetForceVanishesAndDrivesTheHalves) {
  auto params = modulated_cell(16, 0.07);
  ShearCell cell(params);
  cell.set_barostat(false);
  const auto& p = cell.particles();
  double net = 0.0, scale = 0.0, lower = 0.0, upper = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double f = cell.body_force_x(i);
    net += f;
    scale += std::abs(f);
    (p.y[i] < 0.5 * cell.box().length_y ? lower : upper) += f;
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_NEAR(net, 0.0, 1e-13 * scale);
  EXPECT_GT(lower, 0.0);
  EXPECT_LT(upper, 0.0);
  double momentum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) momentum += p.vx[i] * disc_mass(p.radius[i]);
  cell.run(2000);
  double after = 0.0, speed = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    after += p.vx[i] * disc_mass(p.radius[i]);
    speed += std::abs(p.vx[i]) * disc_mass(p.radius[i]);
  }
  ASSERT_GT(speed, 0.0);
  EXPECT_NEAR(after, momentum, 1e-10 * speed);
}

// The profile observer's bins add up to the whole cell: Σ φ_bin = N_bins φ, and the contact stress of
// the bins, distributed along the branch vectors, averages to the cell's contact stress.
TEST(Profiles, BinsAddUpToTheCell) {
  constexpr double tolerance = 1e-12;  // sums of ~10^3 terms of order 1
  auto params = modulated_cell(16, 0.0);
  ShearCell cell(params);
  cell.run(3000);
  cell.start_shearing();
  cell.run(500);
  ProfileSettings settings;
  settings.bins = 8;
  ProfileObserver profiles(params, settings);
  profiles.start(cell);  // one sample
  const auto s = profiles.summary();
  const auto m = cell.measure();
  double phi = 0.0, syy = 0.0, syx = 0.0;
  for (int k = 0; k < settings.bins; ++k) {
    phi += s.packing_fraction.mean[static_cast<std::size_t>(k)] / settings.bins;
    syy += s.sigma_yy.mean[static_cast<std::size_t>(k)] / settings.bins;
    syx += s.sigma_yx.mean[static_cast<std::size_t>(k)] / settings.bins;
  }
  EXPECT_NEAR(phi, m.packing_fraction, tolerance);
  // The kinetic parts differ: the cell's is relative to the linear streaming flow, the bins' to each
  // bin's own mean velocity; in a 256-grain cell that difference is below 1% of the stress.
  const double kinetic_tolerance = 0.01 * std::abs(m.stress.yy);
  EXPECT_NEAR(syy, m.stress.yy, kinetic_tolerance);
  EXPECT_NEAR(syx, m.stress.yx, kinetic_tolerance);
}

// From min_grains_to_share grains the profile observer splits each sample's grains and contact groups
// among the cell's threads and sums every term exactly: its profiles must be those of the same observer
// on one thread, bit for bit, for any team. Two observers of one modulated run, one sharing every sample
// (threshold 0), one never; with plain sums the threads' order of the contacts would differ in the last
// bits.
TEST(Profiles, SharedSampleGivesTheOneThreadSums) {
  for (int threads : {2, 3}) {
    auto params = modulated_cell(16, 0.05);
    params.transient_strain = 0.5;
    params.measure_strain = 1.0;
    params.threads = threads;
    const auto [a, b] =
        shared_and_one_thread_summaries<ProfileObserver>(params, default_profile_settings(params));
    ASSERT_GT(a.samples, 10);
    EXPECT_EQ(a.packing_fraction.mean, b.packing_fraction.mean) << threads;
    EXPECT_EQ(a.velocity_x.mean, b.velocity_x.mean) << threads;
    EXPECT_EQ(a.sigma_yx.mean, b.sigma_yx.mean) << threads;
    EXPECT_EQ(a.sigma_yy.mean, b.sigma_yy.mean) << threads;
    EXPECT_EQ(a.shear_stress.error, b.shear_stress.error) << threads;
    EXPECT_EQ(a.body_force_density.mean, b.body_force_density.mean) << threads;
  }
}

// In the modulated cell the shear stress follows the body force: dτ/dy = −b. A 20x20 cell at I = 0.1,
// A = 0.07, 3 + 6 strains: measured A = 0.0727 ± 0.0095 and χ²/bin = 0.57 of the balance (seed 1, Release).
// The checks allow 3 standard errors on A and a χ²/bin of 3 (p < 1e-4 for 8 bins if the balance held).
TEST(Profiles, ModulatedCellHoldsTheMomentumBalance) {
  auto params = modulated_cell(20, 0.07);
  ShearRun run(params);
  auto owned = std::make_unique<ProfileObserver>(params, default_profile_settings(params));
  const auto* profiles = owned.get();
  run.add_observer(std::move(owned));
  ASSERT_TRUE(run.advance({}));
  const auto s = profiles->summary();
  std::printf("measured A = %.4f +- %.4f, momentum chi2/bin = %.2f\n", s.modulation_measured,
              s.modulation_measured_err, s.momentum_chi2_per_bin);
  EXPECT_NEAR(s.modulation_measured, params.modulation, 3.0 * s.modulation_measured_err);
  EXPECT_LT(s.momentum_chi2_per_bin, 3.0);
  EXPECT_FALSE(s.plug);
  // The shear rate is highest where τ is (y ≈ 0) and lowest at mid-height.
  const auto& rate = s.shear_rate.mean;
  EXPECT_GT(rate.front() + rate.back(), 2.0 * rate[rate.size() / 2]);
}

// Conditioned on the starting height, the homogeneous cell diffuses alike everywhere: the bins' mean
// local D is the whole cell's (the same grains, averaged differently) and the drift vanishes.
TEST(LocalDiffusion, HomogeneousCellAgreesWithTheWholeCell) {
  auto params = modulated_cell(20, 0.0);
  ShearRun run(params);
  auto owned = std::make_unique<LocalDiffusionObserver>(params, default_local_diffusion_settings(params));
  const auto* local = owned.get();
  run.add_observer(std::move(owned));
  ASSERT_TRUE(run.advance({}));
  const auto window_start = 10.0, window_end = local->summary(1.0, 2.0).lag_time.back();
  const auto s = local->summary(window_start, window_end);
  std::size_t fit_start = 0;
  while (s.lag_time[fit_start] < window_start) ++fit_start;
  // The drift vanishes at the start of the fit window and at the longest lag (half the run). Errors
  // from time-origin averages understate the run-to-run scatter ~1.8x (docs/finite-size.md; at the
  // window start too: one realization put a bin at 5.0 stated errors, 2.8 corrected), so the errors are
  // scaled by 1.8 and then each bin must lie within 4 of them (with ~8 bins, a 1e-3 chance of a false
  // alarm for Gaussian errors), and the bins together must give χ²/bin < 3 (p ≈ 2e-3 for 8 bins), which
  // a drift shared by several bins fails long before any one bin reaches 4.
  constexpr double drift_sigmas = 4.0, error_understatement = 1.8, drift_chi2_per_bin = 3.0;
  double mean = 0.0, count = 0.0, chi2_start = 0.0, chi2_end = 0.0;
  for (std::size_t k = 0; k < s.diffusivity.size(); ++k) {
    ASSERT_TRUE(std::isfinite(s.diffusivity[k])) << k;
    mean += s.diffusivity[k];
    count += s.grains_per_origin[k];
    const double err_start = error_understatement * s.drift_err[k][fit_start];
    const double err_end = error_understatement * s.drift_err[k].back();
    EXPECT_NEAR(s.drift[k][fit_start], 0.0, drift_sigmas * err_start) << k;
    EXPECT_NEAR(s.drift[k].back(), 0.0, drift_sigmas * err_end) << k;
    chi2_start += std::pow(s.drift[k][fit_start] / err_start, 2);
    chi2_end += std::pow(s.drift[k].back() / err_end, 2);
  }
  const auto bins = static_cast<double>(s.diffusivity.size());
  std::printf("drift chi2/bin (errors x %.1f): %.2f at the window start, %.2f at the longest lag\n",
              error_understatement, chi2_start / bins, chi2_end / bins);
  EXPECT_LT(chi2_start / bins, drift_chi2_per_bin);
  EXPECT_LT(chi2_end / bins, drift_chi2_per_bin);
  mean /= static_cast<double>(s.diffusivity.size());
  EXPECT_NEAR(count, static_cast<double>(params.grains_x * params.grains_y), 1e-9);
  // The whole cell: variance of all displacements pooled over bins (every bin has ~equal weight).
  double pooled_start = 0.0, pooled_end = 0.0;
  std::size_t i0 = 0, i1 = s.lag_time.size() - 1;
  while (s.lag_time[i0] < window_start) ++i0;
  for (std::size_t k = 0; k < s.variance.size(); ++k) {
    pooled_start += s.variance[k][i0] / static_cast<double>(s.variance.size());
    pooled_end += s.variance[k][i1] / static_cast<double>(s.variance.size());
  }
  const double whole = 0.5 * (pooled_end - pooled_start) / (s.lag_time[i1] - s.lag_time[i0]);
  EXPECT_NEAR(mean, whole, 0.15 * whole);  // a line fit against the two end points of the same data
}

// Colourings follow each other back to back; a colouring starts sharp (σ² = 0) and its stripes hold
// the grains of their bands, spread uniformly at first (variance ≈ w²/12).
TEST(Mixing, ColouringsAndStripes) {
  auto params = modulated_cell(20, 0.0);
  params.measure_strain = 2.0;
  auto settings = default_mixing_settings(params);
  ASSERT_EQ(settings.colourings, 1);    // a measurement shorter than two default colourings keeps one
  settings.records_per_colouring /= 2;  // two colourings of one strain each, back to back
  settings.colourings = 2;
  ShearRun run(params);
  auto owned = std::make_unique<MixingObserver>(settings);
  const auto* mixing = owned.get();
  run.add_observer(std::move(owned));
  ASSERT_TRUE(run.advance({}));
  EXPECT_EQ(mixing->finished_colourings(), settings.colourings);
  const auto a = mixing->averages();
  EXPECT_EQ(a.sigma2.front(), 0.0);
  EXPECT_GT(a.sigma2.back(), 0.0);
  const double height = run.cell().box().length_y;
  const double w = settings.stripe_width * height;
  for (int s = 0; s < settings.stripes; ++s) {
    const double v0 = a.stripe_variance[static_cast<std::size_t>(s)];
    EXPECT_NEAR(v0, w * w / 12.0, 0.25 * w * w / 12.0) << s;  // ~50 grains: a uniform band to ~25%
    const double last = a.stripe_variance[(a.strain.size() - 1) * static_cast<std::size_t>(settings.stripes) +
                                          static_cast<std::size_t>(s)];
    EXPECT_GT(last, v0) << s;
  }
}
