#pragma once
// Multiple-tau correlator (Ramírez, Sukumaran, Vorselaars & Likhtman 2010; the scheme of ESPResSo's
// Correlator and LAMMPS ave/correlate/long) averaged over many channels (grains) and all time origins,
// in constant memory. Level 0 keeps the last p samples; each higher level keeps p averages of pairs of
// the level below, so lags reach p·2^(L−1) samples with L·p values per channel.
//   product:            C(τ) = ⟨a(t) a(t+τ)⟩           (velocity autocorrelation, eq 5)
//   squared_difference: C(τ) = ⟨(a(t+τ) − a(t))²⟩      (mean square displacement, eq 3)
// Sums are also kept per error block (by the time of the later sample), so block estimates of
// anything derived from C(τ) give statistical errors.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace granmix::common {
class Hdf5File;
}

namespace granmix::dem {

enum class CorrelationKind { product = 0, squared_difference = 1 };

class MultipleTauCorrelator {
 public:
  // points_per_level p must be even and ≥ 4; levels ≥ 1; blocks ≥ 1.
  MultipleTauCorrelator(std::size_t channels, int points_per_level, int levels, CorrelationKind kind,
                        int blocks);

  // One sample of every channel; `block` in [0, blocks) says which error block it belongs to.
  void add(std::span<const double> values, int block);

  // Lags in units of the sampling interval, and the correlation averaged over channels and origins
  // (entries with no data are left out of both).
  std::vector<double> lags() const;
  std::vector<double> mean() const;
  std::vector<double> block_mean(int block) const;  // same lags as lags(); NaN where a block has no data
  int blocks() const { return blocks_; }
  std::int64_t samples() const { return samples_; }
  std::size_t channels() const { return channels_; }
  // Largest lag the configuration can reach [samples].
  double max_lag() const;

  void save(common::Hdf5File& file, const std::string& group) const;
  void load(const common::Hdf5File& file, const std::string& group);

 private:
  void push(int level, const double* values, int block);
  std::size_t lag_index(int level, int j) const {
    return static_cast<std::size_t>(level) * points_ + static_cast<std::size_t>(j);
  }
  bool valid_lag(int level, int j) const { return level == 0 || j >= points_ / 2; }

  std::size_t channels_;
  int points_;
  int levels_;
  CorrelationKind kind_;
  int blocks_;
  std::int64_t samples_ = 0;
  std::vector<double> buffer_;                             // [level][slot][channel]
  std::vector<double> accumulator_;                        // [level][channel], pair sums for the next level
  std::vector<std::int64_t> head_, filled_, accumulated_;  // per level
  std::vector<double> sums_;                               // [block][level][j]
  std::vector<double> counts_;                             // [block][level][j]
};

}  // namespace granmix::dem
