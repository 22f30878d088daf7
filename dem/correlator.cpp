#include "dem/correlator.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/hdf5_file.hpp"

namespace granmix::dem {

namespace {
// Partial sums a channel sum keeps apart: four AVX-512 registers (eight AVX2 ones).
constexpr std::size_t sum_lanes = 32;

// Σ term(c) over c < n, as sum_lanes partial sums (lane l takes the channels c ≡ l mod sum_lanes) added
// pairwise at the end: a fixed order, so the result is the same bit for bit for any SIMD width and
// thread. One running sum (an `omp simd` reduction) made every addition wait on the last, and the
// correlators' samples were ~2% of a 10⁴-grain run (perf, docs/dem-validation.md, 2026-12-25).
template <class Term>
double lane_sum(std::size_t n, const Term& term) {
  double partial[sum_lanes] = {};
  std::size_t c = 0;
  for (; c + sum_lanes <= n; c += sum_lanes)
#pragma omp simd
    for (std::size_t l = 0; l < sum_lanes; ++l) partial[l] += term(c + l);
  for (std::size_t l = 0; c + l < n; ++l) partial[l] += term(c + l);
  for (std::size_t width = sum_lanes / 2; width > 0; width /= 2)
    for (std::size_t l = 0; l < width; ++l) partial[l] += partial[l + width];
  return partial[0];
}
}  // namespace

MultipleTauCorrelator::MultipleTauCorrelator(std::size_t channels, int points_per_level, int levels,
                                             CorrelationKind kind, int blocks)
    : channels_(channels), points_(points_per_level), levels_(levels), kind_(kind), blocks_(blocks) {
  if (points_ < 4 || points_ % 2 != 0)
    throw std::invalid_argument("correlator: points_per_level must be even and >= 4");
  if (levels_ < 1 || levels_ > 60) throw std::invalid_argument("correlator: levels must be in [1, 60]");
  if (blocks_ < 1) throw std::invalid_argument("correlator: blocks must be >= 1");
  const auto lv = static_cast<std::size_t>(levels_), p = static_cast<std::size_t>(points_);
  buffer_.assign(lv * p * channels_, 0.0);
  accumulator_.assign(lv * channels_, 0.0);
  head_.assign(lv, -1);
  filled_.assign(lv, 0);
  accumulated_.assign(lv, 0);
  sums_.assign(static_cast<std::size_t>(blocks_) * lv * p, 0.0);
  counts_.assign(sums_.size(), 0.0);
}

void MultipleTauCorrelator::add(std::span<const double> values, int block) {
  if (values.size() != channels_)
    throw std::invalid_argument("correlator: sample has the wrong number of channels");
  if (block < 0 || block >= blocks_) throw std::invalid_argument("correlator: block out of range");
  ++samples_;
  push(0, values.data(), block);
}

void MultipleTauCorrelator::push(int level, const double* values, int block) {
  const auto l = static_cast<std::size_t>(level), p = static_cast<std::size_t>(points_);
  head_[l] = (head_[l] + 1) % points_;
  double* level_buffer = buffer_.data() + l * p * channels_;
  double* newest = level_buffer + static_cast<std::size_t>(head_[l]) * channels_;
  for (std::size_t c = 0; c < channels_; ++c) newest[c] = values[c];
  if (filled_[l] < points_) ++filled_[l];

  double* block_sums = sums_.data() + static_cast<std::size_t>(block) * static_cast<std::size_t>(levels_) * p;
  double* block_counts =
      counts_.data() + static_cast<std::size_t>(block) * static_cast<std::size_t>(levels_) * p;
  for (int j = level == 0 ? 0 : points_ / 2; j < filled_[l]; ++j) {
    const auto slot = static_cast<std::size_t>((head_[l] - j + points_) % points_);
    const double* older = level_buffer + slot * channels_;
    const double sum = kind_ == CorrelationKind::product
                           ? lane_sum(channels_, [&](std::size_t c) { return older[c] * values[c]; })
                           : lane_sum(channels_, [&](std::size_t c) {
                               const double difference = values[c] - older[c];
                               return difference * difference;
                             });
    block_sums[lag_index(level, j)] += sum;
    block_counts[lag_index(level, j)] += static_cast<double>(channels_);
  }

  if (level + 1 >= levels_) return;
  double* pair_sum = accumulator_.data() + l * channels_;
  for (std::size_t c = 0; c < channels_; ++c) pair_sum[c] += values[c];
  if (++accumulated_[l] == 2) {
    for (std::size_t c = 0; c < channels_; ++c) pair_sum[c] *= 0.5;
    push(level + 1, pair_sum, block);
    for (std::size_t c = 0; c < channels_; ++c) pair_sum[c] = 0.0;
    accumulated_[l] = 0;
  }
}

std::vector<double> MultipleTauCorrelator::lags() const {
  std::vector<double> out;
  for (int level = 0; level < levels_; ++level)
    for (int j = 0; j < points_; ++j) {
      if (!valid_lag(level, j)) continue;
      double count = 0.0;
      for (int b = 0; b < blocks_; ++b)
        count += counts_[static_cast<std::size_t>(b) * static_cast<std::size_t>(levels_ * points_) +
                         lag_index(level, j)];
      if (count > 0.0) out.push_back(std::ldexp(static_cast<double>(j), level));
    }
  return out;
}

std::vector<double> MultipleTauCorrelator::mean() const {
  std::vector<double> out;
  const auto stride = static_cast<std::size_t>(levels_ * points_);
  for (int level = 0; level < levels_; ++level)
    for (int j = 0; j < points_; ++j) {
      if (!valid_lag(level, j)) continue;
      double sum = 0.0, count = 0.0;
      for (int b = 0; b < blocks_; ++b) {
        sum += sums_[static_cast<std::size_t>(b) * stride + lag_index(level, j)];
        count += counts_[static_cast<std::size_t>(b) * stride + lag_index(level, j)];
      }
      if (count > 0.0) out.push_back(sum / count);
    }
  return out;
}

std::vector<double> MultipleTauCorrelator::block_mean(int block) const {
  std::vector<double> out;
  const auto stride = static_cast<std::size_t>(levels_ * points_);
  for (int level = 0; level < levels_; ++level)
    for (int j = 0; j < points_; ++j) {
      if (!valid_lag(level, j)) continue;
      double total = 0.0;
      for (int b = 0; b < blocks_; ++b)
        total += counts_[static_cast<std::size_t>(b) * stride + lag_index(level, j)];
      if (total <= 0.0) continue;
      const double count = counts_[static_cast<std::size_t>(block) * stride + lag_index(level, j)];
      out.push_back(count > 0.0
                        ? sums_[static_cast<std::size_t>(block) * stride + lag_index(level, j)] / count
                        : std::numeric_limits<double>::quiet_NaN());
    }
  return out;
}

double MultipleTauCorrelator::max_lag() const {
  return std::ldexp(static_cast<double>(points_ - 1), levels_ - 1);
}

void MultipleTauCorrelator::save(common::Hdf5File& file, const std::string& group) const {
  file.write(group + "/buffer", buffer_);
  file.write(group + "/accumulator", accumulator_);
  file.write(group + "/head", head_);
  file.write(group + "/filled", filled_);
  file.write(group + "/accumulated", accumulated_);
  file.write(group + "/sums", sums_);
  file.write(group + "/counts", counts_);
  const std::vector<std::int64_t> shape{static_cast<std::int64_t>(channels_), points_, levels_,
                                        static_cast<std::int64_t>(kind_),     blocks_, samples_};
  file.write(group + "/shape", shape);
}

void MultipleTauCorrelator::load(const common::Hdf5File& file, const std::string& group) {
  const auto shape = file.read_int64(group + "/shape");
  if (shape.size() != 6 || shape[0] != static_cast<std::int64_t>(channels_) || shape[1] != points_ ||
      shape[2] != levels_ || shape[3] != static_cast<std::int64_t>(kind_) || shape[4] != blocks_)
    throw std::runtime_error("checkpoint " + file.path().string() + ": correlator " + group +
                             " was saved with another configuration");
  auto read_sized = [&](const char* name, auto& target) {
    using T = typename std::remove_reference_t<decltype(target)>::value_type;
    std::vector<T> values;
    if constexpr (std::is_same_v<T, double>)
      values = file.read_doubles(group + "/" + name);
    else
      values = file.read_int64(group + "/" + name);
    if (values.size() != target.size())
      throw std::runtime_error("checkpoint " + file.path().string() + ": " + group + "/" + name +
                               " has the wrong size");
    target = std::move(values);
  };
  read_sized("buffer", buffer_);
  read_sized("accumulator", accumulator_);
  read_sized("head", head_);
  read_sized("filled", filled_);
  read_sized("accumulated", accumulated_);
  read_sized("sums", sums_);
  read_sized("counts", counts_);
  samples_ = shape[5];
}

}  // namespace granmix::dem
