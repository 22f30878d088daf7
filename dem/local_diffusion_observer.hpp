#pragma once
// Diffusion conditioned on the starting height (issue 10, DESIGN.md §7): over grains whose y at the
// time origin t lies in the bin of y0,
//   Δ(τ | y0) = ⟨(y_i(t+τ) − y_i(t))²⟩   and   d(τ | y0) = ⟨y_i(t+τ) − y_i(t)⟩,
// averaged over all grains and origins, for a set of lags τ, with errors from error blocks; the local
// diffusivity D(y0) is half the slope of the variance Δ − d² over a lag window common to all heights
// (the Einstein window of the whole cell, dem/diffusion_observer.hpp: 2D diffusion is not yet Fickian
// right after the ballistic start, so a window per height would measure different things). Constant
// memory: a ring of the last `max lag / origin interval` origins (unwrapped y and bin of every grain),
// independent of the run length.
#include <cstdint>
#include <utility>
#include <vector>

#include "dem/observer.hpp"
#include "dem/parameters.hpp"
#include "dem/profile_observer.hpp"

namespace granmix::dem {

struct LocalDiffusionSettings {
  int bins = 10;                        // bins of y0/L_y (those of the profiles)
  std::int64_t origin_every_steps = 1;  // a new time origin, and a sample of all stored ones, this often
  std::vector<int> lags;                // in origin intervals, increasing; the largest sets the ring size
  int error_blocks = 10;
  std::int64_t expected_origins = 1;  // over the measurement, to assign origins to error blocks
};

// Bins as the profiles; an origin every Ψ/2 of the slowest expected region (paper eq 8 at the predicted
// smallest I(y), or at I for the homogeneous cell), but at least every 0.01 strain; lags 1, 2, 3, 4, 6,
// 8, 12, ... (×√2 steps) reaching max(5 strains, 40 Ψ_slow), at most half the measured strain.
LocalDiffusionSettings default_local_diffusion_settings(const ShearCellParameters& params);

struct LocalDiffusionSummary {
  std::vector<double> y_over_height;  // bin centres y0/L_y
  std::vector<double> lag_time;       // [t_i]
  // [bin][lag]: mean and standard error.
  std::vector<std::vector<double>> msd, msd_err, drift, drift_err, variance, variance_err;
  // Local diffusivity per bin [d²/t_i] from the variance slope over [fit_start, fit_end] (lag times),
  // with its error.
  std::vector<double> diffusivity, diffusivity_err, fit_start, fit_end;
  std::vector<double> grains_per_origin;  // mean number of grains starting in the bin
  std::int64_t origins = 0;
};

class LocalDiffusionObserver final : public Observer {
 public:
  LocalDiffusionObserver(const ShearCellParameters& params, LocalDiffusionSettings settings);
  std::string name() const override { return "local_diffusion"; }
  std::int64_t sample_every_steps() const override { return settings_.origin_every_steps; }
  void start(const ShearCell& cell) override;
  void sample(const ShearCell& cell) override;
  void save(common::Hdf5File& file, const std::string& group) const override;
  void load(const common::Hdf5File& file, const std::string& group) override;
  void write_results(common::Hdf5File& file) const override;

  // D(y0) fitted over lags [window_start, window_end] [t_i]. Throws std::runtime_error before two
  // origins were taken.
  LocalDiffusionSummary summary(double window_start, double window_end) const;
  // The window write_results() fits over (the caller sets it from the whole-cell Einstein fit).
  void set_fit_window(double window_start, double window_end) { window_ = {window_start, window_end}; }
  const LocalDiffusionSettings& settings() const { return settings_; }

 private:
  std::size_t index(int block, int bin, std::size_t lag, int quantity) const {
    return ((static_cast<std::size_t>(block) * static_cast<std::size_t>(settings_.bins) +
             static_cast<std::size_t>(bin)) *
                settings_.lags.size() +
            lag) *
               3 +
           static_cast<std::size_t>(quantity);
  }

  ShearCellParameters params_;
  LocalDiffusionSettings settings_;
  std::size_t grains_ = 0;
  std::size_t ring_size_ = 0;
  std::vector<double> ring_y_;           // [slot][grain id]: unwrapped y at that origin
  std::vector<std::uint16_t> ring_bin_;  // [slot][grain id]: bin of y at that origin
  std::vector<int> ring_block_;          // [slot]: error block of that origin
  std::int64_t origins_ = 0;             // origins taken so far
  std::vector<double> sums_;             // [block][bin][lag][count, Σ Δy, Σ Δy²]
  std::vector<double> origin_counts_;    // [block][bin]: Σ over origins of grains starting in the bin
  std::vector<double> block_origins_;    // [block]
  std::vector<double> scratch_y_;
  std::pair<double, double> window_{0.0, 0.0};
};

}  // namespace granmix::dem
