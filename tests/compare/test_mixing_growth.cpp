#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/mixing.hpp"
#include "compare/mixing_growth.hpp"

using namespace granmix::common;
using namespace granmix::compare;

// A DEM-like series: periodic-erf profiles of width σ² = σ0² + 2Dt over 20 bins, with binomial noise
// of 80 grains per bin, fitted profile by profile and then in time; D must come back within 3 of the
// reported standard errors (and the error must be a sensible fraction of D).
TEST(MixingGrowth, NoisyErfSeriesReturnsItsDiffusivity) {
  constexpr double allowed_sigmas = 3.0;
  const double height = 40.0, diffusivity = 0.012, initial_sigma2 = 0.3;
  const int bins = 20, grains_per_bin = 80;
  std::mt19937_64 rng(9);
  std::vector<double> time, sigma2;
  for (int k = 0; k <= 200; ++k) {
    const double t = 10.0 * k;
    const double s2 = initial_sigma2 + 2.0 * diffusivity * t;
    auto profile = periodic_erf_profile(bins, height, std::sqrt(s2), 0.0, 0.5 * height);
    for (auto& c : profile) {
      std::binomial_distribution<int> draw(grains_per_bin, std::clamp(c, 0.0, 1.0));
      c = static_cast<double>(draw(rng)) / grains_per_bin;
    }
    time.push_back(t);
    sigma2.push_back(fit_mixing_width(profile, height).sigma2);
  }
  const auto fit = fit_mixing_growth(time, sigma2, 200.0, 2000.0);
  EXPECT_GT(fit.diffusivity_err, 0.0);
  EXPECT_LT(fit.diffusivity_err, 0.2 * diffusivity);
  EXPECT_NEAR(fit.diffusivity, diffusivity, allowed_sigmas * fit.diffusivity_err);
}

TEST(MixingGrowth, FickianOnsetOfBallisticThenDiffusiveMsd) {
  // Δ = 2D(τ − T(1 − e^{−τ/T})) (Ornstein–Uhlenbeck): exponent 2 at τ ≪ T, → x/(x − 1) with x = τ/T
  // at τ ≫ T, which is 1.1 at x = 11. The onset is reported at the geometric mid-lag of the first
  // interval below 1.1 (lags 10% apart), so it lies within [10T, 13T].
  const double T = 2.0;
  std::vector<double> lag, msd;
  for (double tau = 0.01; tau < 2000; tau *= 1.1) {
    lag.push_back(tau);
    msd.push_back(2.0 * (tau - T * (1.0 - std::exp(-tau / T))));
  }
  const double onset = fickian_onset(lag, msd);
  EXPECT_GT(onset, 10.0 * T);
  EXPECT_LT(onset, 13.0 * T);
}

TEST(MixingGrowth, TooFewPointsIsAnError) {
  std::vector<double> t{0, 1, 2}, s{0, 1, 2};
  EXPECT_THROW(fit_mixing_growth(t, s, 0, 2), std::invalid_argument);
}
