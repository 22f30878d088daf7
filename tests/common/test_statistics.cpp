#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/statistics.hpp"

using granmix::common::block_average;

// Independent samples: the blocked error must match sigma/sqrt(n). Over 2^14 samples the error
// estimate itself scatters by ~1/sqrt(2*16) ≈ 18% at the coarsest level kept; 35% allows for that
// plus the max-over-levels bias.
TEST(BlockAverage, IndependentSamplesGiveNaiveError) {
  constexpr double tolerance_relative = 0.35;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(3.0, 2.0);
  std::vector<double> samples(1 << 14);
  for (auto& s : samples) s = noise(rng);
  const auto result = block_average(samples);
  const double expected = 2.0 / std::sqrt(static_cast<double>(samples.size()));
  EXPECT_NEAR(result.error, expected, tolerance_relative * expected);
  EXPECT_NEAR(result.mean, 3.0, 4 * expected);
}

// AR(1) with coefficient a: the true error of the mean is sigma_x/sqrt(n) * sqrt((1+a)/(1-a)).
// Naive error would be 4.4x too small for a = 0.9; blocking must recover it within 35%.
TEST(BlockAverage, CorrelatedSamplesRecoverTrueError) {
  constexpr double tolerance_relative = 0.35;
  constexpr double a = 0.9;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> samples(1 << 16);
  double x = 0.0;
  for (auto& s : samples) {
    x = a * x + noise(rng);
    s = x;
  }
  const double sigma_x = 1.0 / std::sqrt(1.0 - a * a);
  const double expected =
      sigma_x / std::sqrt(static_cast<double>(samples.size())) * std::sqrt((1.0 + a) / (1.0 - a));
  const auto result = block_average(samples);
  EXPECT_NEAR(result.error, expected, tolerance_relative * expected);
}

TEST(BlockAverage, EmptyThrows) {
  std::vector<double> none;
  EXPECT_THROW(block_average(none), std::invalid_argument);
}
