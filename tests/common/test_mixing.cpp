// The shared mixing-width routine: the fit recovers σ² from synthetic noisy profiles, and the variance
// mixing index has its limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "common/mixing.hpp"

namespace granmix::common {
namespace {

// Bin noise of 0.02 (a DEM bin of ~50 grains has binomial noise ≈ sqrt(0.25/50) = 0.07; this is a
// better-averaged profile) over 80 bins leaves σ² uncertain by a few percent: 5% is ~3 standard errors
// in a sweep of seeds, and far below the factor-of-two error of a fit that ignores the images.
constexpr double noisy_sigma2_relative_tolerance = 0.05;
// Noise-free profiles are recovered to the fit's convergence tolerance.
constexpr double exact_sigma2_relative_tolerance = 1e-6;

// The model's bin means against an independent evaluation: composite Simpson quadrature of the point
// values ½ erf((y − y_lo − nH)/(√2σ)) − ½ erf((y − y_hi − nH)/(√2σ)), summed over more images than the
// model uses (|n| <= 3 + 10σ/H). The model evaluates erf only inside a window of ±6·√2σ around each
// image and takes the saturated values outside it; this checks that shortcut (and the image count) where
// it matters: a sub-bin σ with an interface on the cell edge, a clean profile, and σ = 0.4 L_y with
// overlapping images. Simpson's error per bin ~ h⁴ max|c⁗|/180 with h = Δy/2000: below 1e-10 even for
// the sharpest case (c⁗ ~ 1/(√2σ)⁵ ≈ 1.6e5 at σ = 0.05 d; h = 3.1e-4 d).
constexpr double quadrature_tolerance = 1e-10;
TEST(MixingWidth, ModelMatchesDirectQuadratureOfTheImageSum) {
  const double height = 39.9;
  constexpr std::size_t bins = 64;
  constexpr int intervals_per_bin = 2000;  // even, for Simpson
  struct Case {
    double sigma, lower, upper;
  };
  for (const Case c :
       {Case{0.05, 0.02, 19.97}, Case{0.3, 0.0, 0.5 * height}, Case{2.0, 5.3, 31.0}, Case{16.0, 3.0, 23.0}}) {
    const auto model = periodic_erf_profile(bins, height, c.sigma, c.lower, c.upper);
    const double bin = height / bins, s = std::sqrt(2.0) * c.sigma, h = bin / intervals_per_bin;
    const int images = 3 + static_cast<int>(std::ceil(10.0 * c.sigma / height));
    auto point = [&](double y) {
      double value = 0.0;
      for (int n = -images; n <= images; ++n)
        value +=
            0.5 * std::erf((y - c.lower - n * height) / s) - 0.5 * std::erf((y - c.upper - n * height) / s);
      return value;
    };
    double worst = 0.0;
    for (std::size_t k = 0; k < bins; ++k) {
      const double a = bin * static_cast<double>(k);
      double sum = point(a) + point(a + bin);
      for (int q = 1; q < intervals_per_bin; ++q) sum += (q % 2 == 1 ? 4.0 : 2.0) * point(a + q * h);
      worst = std::max(worst, std::abs(model[k] - sum * h / 3.0 / bin));
    }
    EXPECT_LT(worst, quadrature_tolerance) << "sigma " << c.sigma;
  }
}

TEST(MixingWidth, RecoversSigmaSquaredFromExactProfiles) {
  const double height = 39.9;
  for (double sigma : {0.3, 2.0, 6.0, 12.0}) {  // sharp (sub-bin), clean, overlapping images
    const auto profile = periodic_erf_profile(64, height, sigma, 0.0, 0.5 * height);
    const auto fit = fit_mixing_width(profile, height);
    EXPECT_NEAR(fit.sigma2, sigma * sigma, exact_sigma2_relative_tolerance * sigma * sigma) << sigma;
    EXPECT_TRUE(fit.converged);
  }
}

TEST(MixingWidth, RecoversSigmaSquaredFromNoisyShiftedProfiles) {
  const double height = 40.0;
  std::mt19937 engine(7);
  // Uniform noise of standard deviation 0.02 (half-width 0.02·√3); what a least-squares fit feels of
  // noise is its variance.
  std::uniform_real_distribution<double> noise(-0.02 * std::sqrt(3.0), 0.02 * std::sqrt(3.0));
  for (double sigma : {1.5, 4.0, 8.0}) {
    // Interfaces displaced from their initial places, as a barostat or a drift would.
    auto profile = periodic_erf_profile(80, height, sigma, 0.7, 0.5 * height - 0.4);
    for (auto& value : profile) value = std::clamp(value + noise(engine), 0.0, 1.0);
    const auto fit = fit_mixing_width(profile, height);
    EXPECT_NEAR(fit.sigma2, sigma * sigma, noisy_sigma2_relative_tolerance * sigma * sigma) << sigma;
    EXPECT_NEAR(fit.lower_interface, 0.7, 0.2 * sigma);
  }
}

// A colouring whose red band starts elsewhere (the shifted phases of the DEM's colourings) is fitted
// as well when the fit is told where the band starts.
TEST(MixingWidth, RecoversShiftedColourings) {
  const double height = 41.3;
  for (double start : {0.125 * height, 0.3 * height}) {
    const auto profile = periodic_erf_profile(40, height, 2.5, start, start + 0.5 * height);
    const auto fit = fit_mixing_width(profile, height, start);
    EXPECT_NEAR(fit.sigma2, 6.25, exact_sigma2_relative_tolerance * 6.25) << start;
    EXPECT_NEAR(fit.lower_interface, start, 1e-6) << start;
    EXPECT_TRUE(fit.converged);
  }
}

TEST(MixingWidth, MixingIndexLimits) {
  const auto unmixed = periodic_erf_profile(50, 1.0, 0.0, 0.0, 0.5);
  EXPECT_NEAR(variance_mixing_index(unmixed, 0.25), 0.0, 1e-15);
  const std::vector<double> mixed(50, 0.5);
  EXPECT_NEAR(variance_mixing_index(mixed, 0.25), 1.0, 1e-15);
}

TEST(MixingWidth, RejectsBadProfiles) {
  EXPECT_THROW(fit_mixing_width(std::vector<double>{0.0, 1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(fit_mixing_width(std::vector<double>{0.0, 1.0, 1.5, 0.0}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace granmix::common
