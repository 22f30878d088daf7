// Fits recover known coefficients and exponents from synthetic noisy data, within their reported
// errors, and those errors are honest: over many synthetic sweeps the true value falls inside the
// ±1.96σ interval about 95% of the time (DESIGN.md §4 "fits recover known parameters").
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "closure/calibration.hpp"
#include "closure/fits.hpp"
#include "synthetic_sweep.hpp"

namespace granmix::closure {
namespace {

using testing::SweepDesign;
using testing::synthetic_sweep;
using testing::TrueLaw;

// A fitted value within this many of its reported standard errors of the truth (a 3σ band fails by
// chance with probability 0.3% per parameter, so ten parameters fail together < 3% of the time with
// the fixed seeds below, which were not tuned).
constexpr double recovery_sigmas = 3.0;
// Two-sided 95% normal quantile.
constexpr double z95 = 1.959964;
// Draws for the coverage checks: the binomial standard deviation of a 95% coverage estimate from 1000
// draws is sqrt(0.95·0.05/1000) ≈ 0.7%.
constexpr int coverage_draws = 1000;
// Accepted coverage band. Lower edge 95% − 3 binomial σ ≈ 0.93. Upper edge: scaling by
// sqrt(max(1, χ²/ν)) widens intervals only when the scatter exceeds the stated errors, which makes them
// slightly conservative (measured 0.95–0.98 here, most for the α(C), β(C) lines with ν = 2; without
// the scaling all six sit at 0.94–0.96), so 0.99 leaves room for that and still rejects errors that
// are systematically too large.
constexpr double coverage_min = 0.93;
constexpr double coverage_max = 0.99;

CalibrationOptions without_bootstrap() {
  CalibrationOptions options;
  options.bootstrap_resamples = 0;
  return options;
}

TEST(PowerLawFit, ExactDataGiveExactParameters) {
  std::vector<Observation> points;
  for (double x : {0.02, 0.05, 0.1, 0.2, 0.5}) points.push_back({x, 0.3 * std::pow(x, -0.5), 0.01});
  const auto fit = fit_power_law(points);
  EXPECT_NEAR(fit.prefactor, 0.3, 1e-12);
  EXPECT_NEAR(fit.exponent, 0.5, 1e-12);
  EXPECT_NEAR(fit.quality.chi_square, 0.0, 1e-20);
  const auto fixed = fit_power_law(points, 0.5);
  EXPECT_NEAR(fixed.prefactor, 0.3, 1e-12);
  EXPECT_TRUE(fixed.exponent_fixed);
  EXPECT_EQ(fixed.quality.degrees_of_freedom, 4);
}

TEST(PowerLawFit, RefusesDegenerateAndInvalidData) {
  std::vector<Observation> one_x{{0.1, 1.0, 0.1}, {0.1, 1.1, 0.1}};
  EXPECT_THROW(fit_power_law(one_x), std::invalid_argument);
  EXPECT_NO_THROW(fit_power_law(one_x, 0.5));
  std::vector<Observation> negative{{0.1, -1.0, 0.1}, {0.2, 1.0, 0.1}};
  EXPECT_THROW(fit_power_law(negative), std::invalid_argument);
  std::vector<Observation> zero_error{{0.1, 1.0, 0.0}, {0.2, 1.0, 0.1}};
  EXPECT_THROW(fit_power_law(zero_error), std::invalid_argument);
  std::vector<Observation> nan{{0.1, std::nan(""), 0.1}, {0.2, 1.0, 0.1}};
  EXPECT_THROW(fit_line(nan), std::invalid_argument);
}

TEST(Calibration, RecoversPaperCoefficientsWithinReportedErrors) {
  const TrueLaw truth;
  std::mt19937_64 rng(7);
  const auto cases = synthetic_sweep(truth, SweepDesign{}, rng);
  const auto cal = calibrate(cases);
  auto expect_within = [](const char* name, double fitted, double error, double exact) {
    SCOPED_TRACE(name);
    EXPECT_GT(error, 0.0);
    EXPECT_LT(std::abs(fitted - exact), recovery_sigmas * error)
        << fitted << " ± " << error << " vs " << exact;
  };
  expect_within("alpha0", cal.alpha.intercept, cal.alpha.intercept_err, truth.alpha0);
  expect_within("alpha1", cal.alpha.slope, cal.alpha.slope_err, truth.alpha1);
  expect_within("beta0", cal.beta.intercept, cal.beta.intercept_err, truth.beta0);
  expect_within("beta1", cal.beta.slope, cal.beta.slope_err, truth.beta1);
  expect_within("a (shared)", cal.delta_v_shared.exponent, cal.delta_v_shared.exponent_err,
                truth.delta_v_exponent);
  expect_within("b (shared)", cal.psi_shared.exponent, cal.psi_shared.exponent_err, truth.psi_exponent);
  expect_within("alpha0 free", cal.alpha_free.intercept, cal.alpha_free.intercept_err, truth.alpha0);
  expect_within("beta0 free", cal.beta_free.intercept, cal.beta_free.intercept_err, truth.beta0);
  for (const auto& level : cal.per_cohesion) {
    ASSERT_TRUE(level.delta_v_free && level.psi_free);
    expect_within("per-C a", level.delta_v_free->exponent, level.delta_v_free->exponent_err,
                  truth.delta_v_exponent);
    expect_within("per-C b", level.psi_free->exponent, level.psi_free->exponent_err, truth.psi_exponent);
    expect_within("per-C alpha", level.delta_v_fixed.prefactor, level.delta_v_fixed.prefactor_err,
                  truth.alpha(level.cohesion_number));
  }
  // Bootstrap intervals bracket the point estimates.
  EXPECT_EQ(cal.bootstrap.resamples, cal.options.bootstrap_resamples);
  EXPECT_LT(cal.bootstrap.alpha0.low, cal.alpha.intercept);
  EXPECT_GT(cal.bootstrap.alpha0.high, cal.alpha.intercept);
  EXPECT_LT(cal.bootstrap.psi_exponent.low, cal.psi_shared.exponent);
  EXPECT_GT(cal.bootstrap.psi_exponent.high, cal.psi_shared.exponent);
  // Range and cell come from the cases.
  EXPECT_DOUBLE_EQ(cal.range.inertial_min, 0.02);
  EXPECT_DOUBLE_EQ(cal.range.inertial_max, 0.5);
  EXPECT_DOUBLE_EQ(cal.range.cohesion_max, 10.0);
  EXPECT_EQ(cal.cell.grains_x, 40);
}

// Bagnold's b is a weighted mean of D/(γ̇d²); data that rise as I falls give χ²/ν ≫ 1, and the error
// is scaled up by it (the fit says the constant law does not describe the data).
TEST(Calibration, BagnoldConstantFlagsItsMisfit) {
  std::mt19937_64 rng(11);
  const auto cal = calibrate(synthetic_sweep(TrueLaw{}, SweepDesign{}, rng), without_bootstrap());
  EXPECT_GT(cal.bagnold.quality.reduced_chi_square(), 10.0);
  EXPECT_GT(cal.bagnold.value, 0.0);
}

// The default law of a closure is the one whose D reproduces the cases' D_einstein best (χ²/ν): for a
// sweep drawn with exponents a = 0.4, b = 0.55 (near this DEM's own) the free-exponent law, whose χ²/ν is
// then far below the paper law's; for a sweep whose D_einstein is constant in units of γ̇d² (Bagnold's
// law, whatever δv and Ψ do), Bagnold's, with χ²/ν near 1 since its b is fitted to exactly those points.
TEST(Calibration, LawSelectionPrefersTheLawTheDataFollow) {
  TrueLaw shallow;
  shallow.delta_v_exponent = 0.4;
  shallow.psi_exponent = 0.55;
  std::mt19937_64 rng(17);
  const auto free_data = calibrate(synthetic_sweep(shallow, SweepDesign{}, rng), without_bootstrap());
  EXPECT_EQ(free_data.law_selection.preferred, DiffusivityLawKind::free_exponents);
  // Paper-exponent D is off by I^(2·0.1 + 0.2) = I^0.4, a factor 4.8 across I = 0.02..0.5.
  constexpr double clear_preference = 10.0;
  EXPECT_GT(free_data.law_selection.paper.reduced_chi_square(),
            clear_preference * free_data.law_selection.free.reduced_chi_square());

  auto cases = synthetic_sweep(TrueLaw{}, SweepDesign{}, rng);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double bagnold_b = 0.2, relative_error = 0.05;
  for (auto& c : cases) {
    c.d_einstein = bagnold_b * (1.0 + relative_error * normal(rng));
    c.d_einstein_err = relative_error * bagnold_b;
  }
  const auto bagnold_data = calibrate(cases, without_bootstrap());
  EXPECT_EQ(bagnold_data.law_selection.preferred, DiffusivityLawKind::bagnold);
  // χ²/ν of ν = 19 honest points: 1 ± 0.32 (σ = sqrt(2/ν)); 0.3..2 is beyond 2σ below and 3σ above.
  EXPECT_GT(bagnold_data.law_selection.bagnold.reduced_chi_square(), 0.3);
  EXPECT_LT(bagnold_data.law_selection.bagnold.reduced_chi_square(), 2.0);
  EXPECT_EQ(bagnold_data.law_selection.bagnold.degrees_of_freedom, static_cast<int>(cases.size()) - 1);
}

struct Coverage {
  int inside = 0, total = 0;
  void add(double estimate, double error, double exact) {
    ++total;
    if (std::abs(estimate - exact) <= z95 * error) ++inside;
  }
  double fraction() const { return static_cast<double>(inside) / total; }
};

TEST(Calibration, NinetyFivePercentIntervalsCoverTheTruth) {
  const TrueLaw truth;
  std::mt19937_64 rng(2024);
  Coverage a0, a1, b0, b1, ea, eb;
  for (int draw = 0; draw < coverage_draws; ++draw) {
    const auto cal = calibrate(synthetic_sweep(truth, SweepDesign{}, rng), without_bootstrap());
    a0.add(cal.alpha.intercept, cal.alpha.intercept_err, truth.alpha0);
    a1.add(cal.alpha.slope, cal.alpha.slope_err, truth.alpha1);
    b0.add(cal.beta.intercept, cal.beta.intercept_err, truth.beta0);
    b1.add(cal.beta.slope, cal.beta.slope_err, truth.beta1);
    ea.add(cal.delta_v_shared.exponent, cal.delta_v_shared.exponent_err, truth.delta_v_exponent);
    eb.add(cal.psi_shared.exponent, cal.psi_shared.exponent_err, truth.psi_exponent);
  }
  for (const auto& [name, c] : {std::pair{"alpha0", a0}, std::pair{"alpha1", a1}, std::pair{"beta0", b0},
                                std::pair{"beta1", b1}, std::pair{"a", ea}, std::pair{"b", eb}}) {
    std::printf("coverage of the 95%% interval for %-6s: %.3f (%d draws)\n", name, c.fraction(), c.total);
    EXPECT_GE(c.fraction(), coverage_min) << name;
    EXPECT_LE(c.fraction(), coverage_max) << name;
  }
}

// Stated errors 3× too small: the sqrt(χ²/ν) scaling must restore honest intervals. With ν = 18 the
// scale itself is estimated, so the 95% interval uses Student's t quantile for 18 degrees of freedom.
TEST(PowerLawFit, UnderstatedErrorsAreScaledToTheScatter) {
  constexpr double understatement = 3.0;
  constexpr double t95_nu18 = 2.100922;
  constexpr double relative_error = 0.05;
  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal(0.0, 1.0);
  Coverage scaled, unscaled;
  for (int draw = 0; draw < coverage_draws; ++draw) {
    std::vector<Observation> points;
    for (int k = 0; k < 20; ++k) {
      const double x = 0.01 * std::pow(50.0, k / 19.0);
      const double y = 0.3 * std::pow(x, -0.5) * std::exp(understatement * relative_error * normal(rng));
      points.push_back({x, y, relative_error * y});
    }
    const auto fit = fit_power_law(points);
    ASSERT_EQ(fit.quality.degrees_of_freedom, 18);
    scaled.add(fit.exponent, fit.exponent_err * t95_nu18 / z95, 0.5);
    unscaled.add(fit.exponent, fit.exponent_err / fit.quality.error_scale(), 0.5);
  }
  std::printf("understated errors: coverage %.3f with scaling, %.3f without\n", scaled.fraction(),
              unscaled.fraction());
  EXPECT_GE(scaled.fraction(), coverage_min);
  EXPECT_LE(scaled.fraction(), coverage_max);
  EXPECT_LT(unscaled.fraction(), 0.6);  // ±1.96σ/3 covers about 50%
}

TEST(Calibration, RefusesMixedCellsAndSingleCohesionLevel) {
  std::mt19937_64 rng(3);
  auto cases = synthetic_sweep(TrueLaw{}, SweepDesign{}, rng);
  auto mixed = cases;
  mixed[3].grains_x = 100;
  EXPECT_THROW(calibrate(mixed, without_bootstrap()), std::invalid_argument);
  SweepDesign one_level;
  one_level.cohesion_numbers = {0.0};
  EXPECT_THROW(calibrate(synthetic_sweep(TrueLaw{}, one_level, rng), without_bootstrap()),
               std::invalid_argument);
  auto broken = cases;
  broken[0].psi_err = 0.0;
  try {
    calibrate(broken, without_bootstrap());
    FAIL() << "zero error accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("psi_err"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granmix::closure

namespace granmix::closure {

// The rheology fit recovers a known μ(I, C), φ(I, C) from a noisy sweep within its stated errors, and
// its inverse gives back I.
TEST(Rheology, FitRecoversKnownRheologyWithinErrors) {
  constexpr double sigmas = 4.0;  // each coefficient within 4 standard errors (p ≈ 6e-5 per coefficient)
  std::mt19937_64 rng(11);
  const granmix::closure::testing::TrueRheology truth;
  namespace synthetic = granmix::closure::testing;
  const auto cases = synthetic::synthetic_sweep(synthetic::TrueLaw{}, synthetic::SweepDesign{}, rng, truth);
  std::vector<RheologyObservation> points;
  for (const auto& c : cases)
    points.push_back({c.inertial_number, c.cohesion_number, c.friction, c.friction_err, c.packing_fraction,
                      c.packing_fraction_err});
  const auto fit = fit_rheology(points, {0.02, 0.5, 0.0, 10.0});
  const auto& law = fit.law;
  auto expect = [&](const LinearInCohesion& k, double c0, double c1, const char* name) {
    EXPECT_NEAR(k.intercept, c0, sigmas * k.intercept_err) << name;
    EXPECT_NEAR(k.slope, c1, sigmas * k.slope_err) << name;
    EXPECT_GT(k.intercept_err, 0.0) << name;
  };
  expect(law.friction_static, truth.mu_s0, truth.mu_s1, "mu_s");
  expect(law.friction_limit, truth.mu_20, truth.mu_21, "mu_2");
  expect(law.inertial_scale, truth.i0_0, truth.i0_1, "I0");
  expect(law.packing_dense, truth.phi_00, truth.phi_01, "phi_0");
  expect(law.packing_slope, truth.phi_10, truth.phi_11, "phi_1");
  EXPECT_LT(fit.friction_quality.reduced_chi_square(), 2.0);  // honest errors: χ²/ν ≈ 1
  for (double i : {0.01, 0.07, 0.3})
    for (double c : {0.0, 4.0}) {
      const auto back = law.inertial_number(law.friction(i, c), c);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(*back, i, 1e-12 * i);
    }
  EXPECT_FALSE(
      law.inertial_number(law.friction_static.at(2.0) - 1e-3, 2.0).has_value());  // below yield: a plug
  std::vector<RheologyObservation> too_few(points.begin(), points.begin() + 5);
  EXPECT_THROW(fit_rheology(too_few, {0.02, 0.5, 0.0, 10.0}), std::invalid_argument);
}

}  // namespace granmix::closure
