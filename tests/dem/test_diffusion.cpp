// The diffusion measurements on signals with known answers, and Lees–Edwards unwrapping.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/correlator.hpp"
#include "dem/diffusion_analysis.hpp"
#include "dem/shear_cell.hpp"
#include "test_support.hpp"

using namespace granmix::dem;

// Random walk with step variance s² per sample: MSD(τ) = s² τ exactly in expectation. 400 channels
// × 20000 samples: the slope's relative scatter over lags up to 2000 is ≈ sqrt(2000/20000/400)·√2 ≈
// 2%, so 6% is a 3σ band.
TEST(Correlator, RandomWalkMsdSlope) {
  constexpr double tolerance_relative = 0.06;
  constexpr std::size_t channels = 400;
  constexpr double step_sigma = 0.3;
  MultipleTauCorrelator msd(channels, 16, 8, CorrelationKind::squared_difference, 4);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> step(0.0, step_sigma);
  std::vector<double> position(channels, 0.0);
  const int samples = 20000;
  for (int t = 0; t < samples; ++t) {
    for (auto& x : position) x += step(rng);
    msd.add(position, t * 4 / samples);
  }
  const auto lags = msd.lags();
  const auto values = msd.mean();
  const double D = einstein_diffusivity(lags, values, 100.0, msd.max_lag());
  EXPECT_NEAR(2.0 * D, step_sigma * step_sigma, tolerance_relative * step_sigma * step_sigma);
}

// Ballistic motion x = v t: block-averaged positions of a straight line lie on the same line, so the
// multiple-tau MSD is ⟨v²⟩τ² to round-off at every level.
TEST(Correlator, BallisticMsdIsQuadratic) {
  constexpr double tolerance_relative = 1e-9;
  constexpr std::size_t channels = 50;
  MultipleTauCorrelator msd(channels, 16, 6, CorrelationKind::squared_difference, 1);
  std::vector<double> velocity(channels), position(channels);
  double mean_v2 = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    velocity[c] = 0.1 + 0.01 * static_cast<double>(c);
    mean_v2 += velocity[c] * velocity[c] / channels;
  }
  for (int t = 0; t < 3000; ++t) {
    for (std::size_t c = 0; c < channels; ++c) position[c] = velocity[c] * t;
    msd.add(position, 0);
  }
  const auto lags = msd.lags();
  const auto values = msd.mean();
  ASSERT_GT(lags.size(), 40u);
  for (std::size_t k = 1; k < lags.size(); ++k)
    EXPECT_NEAR(values[k], mean_v2 * lags[k] * lags[k], tolerance_relative * mean_v2 * lags[k] * lags[k])
        << lags[k];
}

// Every channel, origin and level counted once: the correlator's means against a direct sum over all
// origins of the same random samples, for both kinds. 2500 channels (not a whole number of the channel
// sums' 32 lanes, so their remainder is summed too) × 40 samples on 3 levels of 8 points. The terms
// are at most 4 in size and the two sums differ only in their order (~1e-16 of a term each, ~1e-14 for
// a mean over 10⁵ terms), while a channel counted twice or left out moves a mean by ~1e-5: 1e-12.
TEST(Correlator, EveryChannelOriginAndLevelCountedOnce) {
  constexpr double tolerance = 1e-12;
  constexpr std::size_t channels = 2500;
  constexpr int points = 8, levels = 3, samples = 40;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::vector<std::vector<double>> series(samples, std::vector<double>(channels));
  for (auto& sample : series)
    for (auto& v : sample) v = value(rng);
  for (const auto kind : {CorrelationKind::product, CorrelationKind::squared_difference}) {
    MultipleTauCorrelator correlator(channels, points, levels, kind, 1);
    for (const auto& sample : series) correlator.add(sample, 0);
    // The direct sums: level L's series is level L−1's averaged in pairs.
    std::vector<double> expected;
    auto level_series = series;
    for (int level = 0; level < levels; ++level) {
      for (int j = level == 0 ? 0 : points / 2; j < points; ++j) {
        double sum = 0.0, count = 0.0;
        for (std::size_t s = static_cast<std::size_t>(j); s < level_series.size(); ++s)
          for (std::size_t c = 0; c < channels; ++c) {
            const double now = level_series[s][c], then = level_series[s - static_cast<std::size_t>(j)][c];
            sum += kind == CorrelationKind::product ? now * then : (now - then) * (now - then);
            count += 1.0;
          }
        if (count > 0.0) expected.push_back(sum / count);
      }
      std::vector<std::vector<double>> coarser(level_series.size() / 2, std::vector<double>(channels));
      for (std::size_t s = 0; s < coarser.size(); ++s)
        for (std::size_t c = 0; c < channels; ++c)
          coarser[s][c] = 0.5 * (level_series[2 * s][c] + level_series[2 * s + 1][c]);
      level_series = std::move(coarser);
    }
    const auto means = correlator.mean();
    ASSERT_EQ(means.size(), expected.size());
    for (std::size_t k = 0; k < means.size(); ++k) EXPECT_NEAR(means[k], expected[k], tolerance) << k;
  }
}

// Ornstein–Uhlenbeck velocity with correlation time τ_c (in samples): C(τ) = exp(−τ/τ_c), so its
// integral is τ_c. Truncating at the first (noise) zero crossing loses e^(−τ_cross/τ_c)·τ_c, and the
// trapezoid rule at Δ = τ_c/20 overestimates by ≈ (1/12)(Δ/τ_c)² : both below 2%. Statistical scatter
// of the integral with 200 channels × 40000 samples is ≈ 1%: tolerance 5%.
TEST(Correlator, OrnsteinUhlenbeckPersistenceTime) {
  constexpr double tolerance_relative = 0.05;
  constexpr std::size_t channels = 200;
  constexpr double correlation_time = 20.0;  // samples
  const double a = std::exp(-1.0 / correlation_time);
  MultipleTauCorrelator vacf(channels, 16, 8, CorrelationKind::product, 1);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, std::sqrt(1.0 - a * a));
  std::normal_distribution<double> initial(0.0, 1.0);
  std::vector<double> v(channels);
  for (auto& x : v) x = initial(rng);
  for (int t = 0; t < 40000; ++t) {
    for (auto& x : v) x = a * x + noise(rng);
    vacf.add(v, 0);
  }
  auto c = vacf.mean();
  const double c0 = c.front();
  for (auto& x : c) x /= c0;
  const auto psi = integrate_to_first_zero(vacf.lags(), c);
  EXPECT_TRUE(psi.reached_zero);
  EXPECT_NEAR(psi.integral, correlation_time, tolerance_relative * correlation_time);
}

TEST(Correlator, FirstZeroCrossingRule) {
  // Piecewise-linear C: 1 at 0, 0.5 at 1, −0.5 at 2 → crossing at 1.5; area 0.75 + 0.125.
  const std::vector<double> lags{0.0, 1.0, 2.0, 3.0};
  const std::vector<double> c{1.0, 0.5, -0.5, 0.7};
  const auto r = integrate_to_first_zero(lags, c);
  EXPECT_TRUE(r.reached_zero);
  EXPECT_DOUBLE_EQ(r.cutoff, 1.5);
  EXPECT_DOUBLE_EQ(r.integral, 0.875);
}

// A free grain moving up through the sheared boundary many times: y_unwrapped stays the straight
// line y0 + v t, v_x jumps by −γ̇L_y at each crossing, wrapped x takes the −Δx shift, and the x
// displacement relative to the mean flow is the continuous −γ̇[(y0 − L_y/2)t + v t²/2].
TEST(LeesEdwards, UnwrappingAcrossTheShearedBoundary) {
  using granmix::dem::testing::make_box;
  using granmix::dem::testing::make_particles;
  constexpr double tolerance = 1e-9;  // round-off over ~6e4 steps of O(1) increments
  ShearCellParameters params;
  params.grains_x = params.grains_y = 4;
  const double length = 8.0, shear_rate = 0.2, speed = 3.0, y0 = 6.0, x0 = 1.0;
  ShearCell cell(params, make_particles({{x0, y0, 0.0, speed, 0.0, 0.5}}),
                 make_box(length, length, shear_rate));
  cell.set_barostat(false);
  auto modulo = [&](double x) { return x - std::floor(x / length) * length; };
  double total_shift = 0.0;  // Σ Δx taken at the crossings
  int crossings = 0;
  double last_y = y0;
  const auto steps = static_cast<std::int64_t>(40.0 / cell.time_step());  // ≈ 15 crossings
  for (std::int64_t s = 0; s < steps; ++s) {
    cell.step();
    const auto& p = cell.particles();
    if (p.y[0] < last_y) {  // wrapped through the top during this step
      ++crossings;
      total_shift += cell.box().shear_offset;
      EXPECT_NEAR(p.vx[0], -crossings * shear_rate * length, tolerance);
    }
    last_y = p.y[0];
    // Wrapped x = unwrapped lab x minus the shifts taken, modulo L_x.
    const double expected = modulo(x0 + cell.unwrapped_x(0) - total_shift);
    const double difference = std::abs(p.x[0] - expected);
    EXPECT_LT(std::min(difference, length - difference), 1e-7) << "step " << s;
  }
  const double t = cell.time();
  ASSERT_GE(crossings, 10);
  EXPECT_NEAR(cell.unwrapped_y(0), speed * t, tolerance * speed * t);
  const double nonaffine_expected = -shear_rate * ((y0 - 0.5 * length) * t + 0.5 * speed * t * t);
  EXPECT_NEAR(cell.nonaffine_x(0), nonaffine_expected, 1e-6 * std::abs(nonaffine_expected));
}
