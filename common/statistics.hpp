#pragma once
// Statistical errors of time-correlated series by block averaging (Flyvbjerg & Petersen 1989).
// Every mean granmix reports comes with an error from here.
#include <cstddef>
#include <span>
#include <vector>

namespace granmix::common {

struct MeanWithError {
  double mean = 0.0;
  double error = 0.0;  // standard error of the mean, same unit as the samples
  std::size_t samples = 0;
};

// Smallest number of blocks a blocking level must keep for its error estimate to be used.
// With fewer blocks the estimate of the standard error itself scatters by more than 1/sqrt(2*15) ≈ 18%.
inline constexpr std::size_t min_blocks_for_error = 16;

// Mean and standard error of a correlated series: the series is blocked by successive halving, the
// naive standard error is computed at every level that keeps at least min_blocks_for_error blocks, and
// the largest (the plateau or beyond, i.e. conservative) is reported. An empty series throws.
MeanWithError block_average(std::span<const double> samples);

// Error of f = g(a, b) by first-order propagation for independent a, b: f = a / b.
MeanWithError ratio(const MeanWithError& numerator, const MeanWithError& denominator);

// Streaming mean and variance (Welford), for per-sample averages over grains.
class RunningMoments {
 public:
  void add(double value) {
    ++count_;
    const double delta = value - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (value - mean_);
  }
  std::size_t count() const { return count_; }
  double mean() const { return mean_; }
  double variance() const { return count_ > 1 ? m2_ / static_cast<double>(count_ - 1) : 0.0; }

 private:
  std::size_t count_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

}  // namespace granmix::common
