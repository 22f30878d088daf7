#include "common/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granmix::common {

namespace {
double naive_standard_error(const std::vector<double>& values, double mean) {
  const auto n = static_cast<double>(values.size());
  double sum_sq = 0.0;
  for (double v : values) sum_sq += (v - mean) * (v - mean);
  return std::sqrt(sum_sq / (n * (n - 1.0)));
}
}  // namespace

MeanWithError block_average(std::span<const double> samples) {
  if (samples.empty()) throw std::invalid_argument("block_average: no samples");
  MeanWithError result;
  result.samples = samples.size();
  double sum = 0.0;
  for (double v : samples) sum += v;
  result.mean = sum / static_cast<double>(samples.size());
  if (samples.size() < 2) return result;

  std::vector<double> blocks(samples.begin(), samples.end());
  double largest_error = naive_standard_error(blocks, result.mean);
  while (blocks.size() / 2 >= min_blocks_for_error) {
    std::vector<double> halved(blocks.size() / 2);
    for (std::size_t k = 0; k < halved.size(); ++k) halved[k] = 0.5 * (blocks[2 * k] + blocks[2 * k + 1]);
    blocks.swap(halved);
    // Dropping an odd last sample shifts the block mean slightly; use the blocks' own mean.
    double block_sum = 0.0;
    for (double v : blocks) block_sum += v;
    largest_error = std::max(largest_error,
                             naive_standard_error(blocks, block_sum / static_cast<double>(blocks.size())));
  }
  result.error = largest_error;
  return result;
}

MeanWithError ratio(const MeanWithError& numerator, const MeanWithError& denominator) {
  MeanWithError r;
  r.samples = std::min(numerator.samples, denominator.samples);
  r.mean = numerator.mean / denominator.mean;
  const double rel_num = numerator.mean != 0.0 ? numerator.error / numerator.mean : 0.0;
  const double rel_den = denominator.error / denominator.mean;
  r.error = std::abs(r.mean) * std::sqrt(rel_num * rel_num + rel_den * rel_den);
  return r;
}

}  // namespace granmix::common
