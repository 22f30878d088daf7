#include "dem/local_diffusion_observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "closure/paper_law.hpp"
#include "common/hdf5_file.hpp"
#include "dem/body_force.hpp"
#include "dem/diffusion_analysis.hpp"
#include "dem/shear_cell.hpp"

namespace granmix::dem {

namespace {

// An origin every half persistence time of the slowest region resolves the ballistic-to-Fickian
// crossover, and the lags grow by √2 up to the reach of the MSD (as diffusion_observer.cpp, with Ψ of
// the slowest region: its Fickian regime starts last).
constexpr double origins_per_psi = 2.0;
constexpr double min_origin_strain = 0.01;
constexpr double min_reach_strain = 5.0;
constexpr double min_reach_psi = 40.0;
constexpr double max_reach_fraction_of_run = 0.5;
constexpr double lag_growth = 1.41421356237;
constexpr int quantities = 3;  // count, Σ Δy, Σ Δy²

}  // namespace

LocalDiffusionSettings default_local_diffusion_settings(const ShearCellParameters& params) {
  LocalDiffusionSettings s;
  s.bins = default_profile_settings(params).bins;
  const auto derived = derive(params);
  const double slowest_inertial = std::max(
      quasi_static_inertial_number,
      params.modulation > 0.0 ? predicted_min_inertial_number(params.inertial_number, params.modulation)
                              : params.inertial_number);
  const double psi_slow =
      closure::paper::persistence_time(slowest_inertial, params.cohesion_number);  // [t_i]
  const double interval =
      std::max(psi_slow / origins_per_psi, min_origin_strain / derived.shear_rate);  // [t_i]
  s.origin_every_steps = std::max<std::int64_t>(1, std::llround(interval / derived.time_step));
  const double interval_time = static_cast<double>(s.origin_every_steps) * derived.time_step;
  double reach = std::max(min_reach_strain / derived.shear_rate, min_reach_psi * psi_slow);
  reach = std::min(reach, max_reach_fraction_of_run * params.measure_strain / derived.shear_rate);
  const int max_lag = std::max(2, static_cast<int>(std::ceil(reach / interval_time)));
  for (double lag = 1.0; static_cast<int>(std::lround(lag)) <= max_lag; lag *= lag_growth) {
    const int l = static_cast<int>(std::lround(lag));
    if (s.lags.empty() || l > s.lags.back()) s.lags.push_back(l);
  }
  s.expected_origins =
      std::max<std::int64_t>(1, std::llround(params.measure_strain / derived.strain_per_step /
                                             static_cast<double>(s.origin_every_steps)));
  return s;
}

LocalDiffusionObserver::LocalDiffusionObserver(const ShearCellParameters& params,
                                               LocalDiffusionSettings settings)
    : params_(params), settings_(std::move(settings)) {
  if (settings_.bins < 2 || settings_.bins > std::numeric_limits<std::uint16_t>::max())
    throw std::invalid_argument("local diffusion: bins out of range");
  if (settings_.lags.empty() || settings_.lags.front() < 1 ||
      !std::is_sorted(settings_.lags.begin(), settings_.lags.end()))
    throw std::invalid_argument("local diffusion: lags must be increasing and >= 1");
  if (settings_.error_blocks < 2) throw std::invalid_argument("local diffusion: error_blocks must be >= 2");
  ring_size_ = static_cast<std::size_t>(settings_.lags.back());
  const auto blocks = static_cast<std::size_t>(settings_.error_blocks),
             bins = static_cast<std::size_t>(settings_.bins);
  sums_.assign(blocks * bins * settings_.lags.size() * quantities, 0.0);
  origin_counts_.assign(blocks * bins, 0.0);
  block_origins_.assign(blocks, 0.0);
  ring_block_.assign(ring_size_, 0);
}

void LocalDiffusionObserver::start(const ShearCell& cell) {
  grains_ = cell.particles().size();
  ring_y_.assign(ring_size_ * grains_, 0.0);
  ring_bin_.assign(ring_size_ * grains_, 0);
  std::fill(sums_.begin(), sums_.end(), 0.0);
  std::fill(origin_counts_.begin(), origin_counts_.end(), 0.0);
  std::fill(block_origins_.begin(), block_origins_.end(), 0.0);
  origins_ = 0;
  sample(cell);
}

void LocalDiffusionObserver::sample(const ShearCell& cell) {
  const auto& p = cell.particles();
  to_id_order(
      p, [&](std::size_t k) { return cell.unwrapped_y(k); }, scratch_y_);
  // Displacements since every stored origin a lag ago, binned by that origin's height.
  for (std::size_t l = 0; l < settings_.lags.size(); ++l) {
    const auto lag = static_cast<std::int64_t>(settings_.lags[l]);
    if (origins_ < lag) break;
    const std::size_t slot =
        static_cast<std::size_t>((origins_ - lag) % static_cast<std::int64_t>(ring_size_));
    const double* y0 = ring_y_.data() + slot * grains_;
    const std::uint16_t* bin = ring_bin_.data() + slot * grains_;
    const int block = ring_block_[slot];
    for (std::size_t id = 0; id < grains_; ++id) {
      const double dy = scratch_y_[id] - y0[id];
      double* s = sums_.data() + index(block, bin[id], l, 0);
      s[0] += 1.0;
      s[1] += dy;
      s[2] += dy * dy;
    }
  }
  // This time becomes an origin.
  const int block = static_cast<int>(std::min<std::int64_t>(
      settings_.error_blocks - 1, origins_ * settings_.error_blocks / settings_.expected_origins));
  const std::size_t slot = static_cast<std::size_t>(origins_ % static_cast<std::int64_t>(ring_size_));
  std::copy(scratch_y_.begin(), scratch_y_.end(),
            ring_y_.begin() + static_cast<std::ptrdiff_t>(slot * grains_));
  const double height = cell.box().length_y;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    const int b = std::min(settings_.bins - 1, static_cast<int>(p.y[k] / height * settings_.bins));
    ring_bin_[slot * grains_ + id] = static_cast<std::uint16_t>(b);
    origin_counts_[static_cast<std::size_t>(block) * static_cast<std::size_t>(settings_.bins) +
                   static_cast<std::size_t>(b)] += 1.0;
  }
  ring_block_[slot] = block;
  block_origins_[static_cast<std::size_t>(block)] += 1.0;
  ++origins_;
}

LocalDiffusionSummary LocalDiffusionObserver::summary(double window_start, double window_end) const {
  if (origins_ < 2) throw std::runtime_error("local diffusion: fewer than two time origins");
  LocalDiffusionSummary out;
  out.origins = origins_;
  const int bins = settings_.bins;
  const std::size_t lags = settings_.lags.size();
  const double interval = static_cast<double>(settings_.origin_every_steps) * derive(params_).time_step;
  for (int l : settings_.lags) out.lag_time.push_back(l * interval);
  for (int k = 0; k < bins; ++k) out.y_over_height.push_back((k + 0.5) / bins);
  std::vector<int> used;
  for (int b = 0; b < settings_.error_blocks; ++b)
    if (block_origins_[static_cast<std::size_t>(b)] > 0) used.push_back(b);
  double total_origins = 0.0;
  for (double o : block_origins_) total_origins += o;
  auto resize = [&](std::vector<std::vector<double>>& v) {
    v.assign(static_cast<std::size_t>(bins), std::vector<double>(lags));
  };
  resize(out.msd), resize(out.msd_err), resize(out.drift), resize(out.drift_err), resize(out.variance),
      resize(out.variance_err);
  out.diffusivity.assign(static_cast<std::size_t>(bins), std::nan(""));
  out.diffusivity_err = out.fit_start = out.fit_end = out.diffusivity;
  out.grains_per_origin.assign(static_cast<std::size_t>(bins), 0.0);

  for (int k = 0; k < bins; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    for (int b : used)
      out.grains_per_origin[kk] +=
          origin_counts_[static_cast<std::size_t>(b) * static_cast<std::size_t>(bins) + kk];
    out.grains_per_origin[kk] /= total_origins;
    // Per lag: the pooled mean over all blocks, and the block-to-block error.
    std::vector<std::vector<double>> block_variance(used.size(), std::vector<double>(lags, std::nan("")));
    for (std::size_t l = 0; l < lags; ++l) {
      double n = 0, s1 = 0, s2 = 0;
      std::vector<double> m_blocks, d_blocks, v_blocks;
      for (std::size_t u = 0; u < used.size(); ++u) {
        const double* s = sums_.data() + index(used[u], k, l, 0);
        n += s[0];
        s1 += s[1];
        s2 += s[2];
        if (s[0] > 0) {
          const double mean = s[1] / s[0], msd = s[2] / s[0];
          m_blocks.push_back(msd);
          d_blocks.push_back(mean);
          v_blocks.push_back(msd - mean * mean);
          block_variance[u][l] = msd - mean * mean;
        }
      }
      if (n <= 0) {
        out.msd[kk][l] = out.drift[kk][l] = out.variance[kk][l] = std::nan("");
        out.msd_err[kk][l] = out.drift_err[kk][l] = out.variance_err[kk][l] = std::nan("");
        continue;
      }
      out.msd[kk][l] = s2 / n;
      out.drift[kk][l] = s1 / n;
      out.variance[kk][l] = s2 / n - (s1 / n) * (s1 / n);
      out.msd_err[kk][l] = block_estimate(m_blocks).error;
      out.drift_err[kk][l] = block_estimate(d_blocks).error;
      out.variance_err[kk][l] = block_estimate(v_blocks).error;
    }
    out.fit_start[kk] = window_start;
    out.fit_end[kk] = window_end;
    const double t0 = window_start, t1 = window_end;
    // einstein_diffusivity fits Δ = 2Dτ + c and returns D: here Δ is the variance of the displacement.
    auto slope_of = [&](const std::vector<double>& variance) {
      try {
        return einstein_diffusivity(out.lag_time, variance, t0, t1);
      } catch (const std::invalid_argument&) {
        return std::nan("");
      }
    };
    out.diffusivity[kk] = slope_of(out.variance[kk]);
    std::vector<double> block_d;
    for (const auto& v : block_variance) block_d.push_back(slope_of(v));
    out.diffusivity_err[kk] = block_estimate(block_d).error;
  }
  return out;
}

void LocalDiffusionObserver::save(common::Hdf5File& file, const std::string& group) const {
  if (origins_ == 0) return;
  file.write(group + "/ring_y", ring_y_);
  file.write(group + "/ring_bin", std::vector<std::int64_t>(ring_bin_.begin(), ring_bin_.end()));
  file.write(group + "/ring_block", std::vector<std::int64_t>(ring_block_.begin(), ring_block_.end()));
  file.write(group + "/sums", sums_);
  file.write(group + "/origin_counts", origin_counts_);
  file.write(group + "/block_origins", block_origins_);
  file.write(group + "/state", std::vector<std::int64_t>{origins_, static_cast<std::int64_t>(grains_)});
}

void LocalDiffusionObserver::load(const common::Hdf5File& file, const std::string& group) {
  if (!file.exists(group + "/state")) return;
  const auto state = file.read_int64(group + "/state");
  if (state.size() != 2 || state[0] < 0 || state[1] < 1)
    throw std::runtime_error("checkpoint " + file.path().string() + ": " + group + " state is damaged");
  grains_ = static_cast<std::size_t>(state[1]);
  origins_ = state[0];
  ring_y_ = file.read_doubles(group + "/ring_y");
  const auto bins = file.read_int64(group + "/ring_bin");
  const auto blocks = file.read_int64(group + "/ring_block");
  auto sums = file.read_doubles(group + "/sums");
  auto counts = file.read_doubles(group + "/origin_counts");
  auto block_origins = file.read_doubles(group + "/block_origins");
  if (ring_y_.size() != ring_size_ * grains_ || bins.size() != ring_y_.size() ||
      blocks.size() != ring_size_ || sums.size() != sums_.size() || counts.size() != origin_counts_.size() ||
      block_origins.size() != block_origins_.size())
    throw std::runtime_error("checkpoint " + file.path().string() + ": " + group +
                             " was saved with other settings");
  ring_bin_.resize(bins.size());
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (bins[k] < 0 || bins[k] >= settings_.bins)
      throw std::runtime_error("checkpoint " + file.path().string() + ": " + group +
                               " holds a bin out of range");
    ring_bin_[k] = static_cast<std::uint16_t>(bins[k]);
  }
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    if (blocks[k] < 0 || blocks[k] >= settings_.error_blocks)
      throw std::runtime_error("checkpoint " + file.path().string() + ": " + group +
                               " holds a block out of range");
    ring_block_[k] = static_cast<int>(blocks[k]);
  }
  sums_ = std::move(sums);
  origin_counts_ = std::move(counts);
  block_origins_ = std::move(block_origins);
}

void LocalDiffusionObserver::write_results(common::Hdf5File& file) const {
  if (origins_ < 2) return;
  const auto s = summary(window_.first, window_.second);
  const std::size_t bins = s.y_over_height.size(), lags = s.lag_time.size();
  auto flat = [&](const std::vector<std::vector<double>>& v) {
    std::vector<double> out;
    for (const auto& row : v) out.insert(out.end(), row.begin(), row.end());
    return out;
  };
  file.write("local_diffusion/y_over_height", s.y_over_height);
  file.write("local_diffusion/lag_time", s.lag_time);
  file.write_2d("local_diffusion/msd", flat(s.msd), bins, lags);
  file.write_2d("local_diffusion/msd_err", flat(s.msd_err), bins, lags);
  file.write_2d("local_diffusion/drift", flat(s.drift), bins, lags);
  file.write_2d("local_diffusion/drift_err", flat(s.drift_err), bins, lags);
  file.write_2d("local_diffusion/variance", flat(s.variance), bins, lags);
  file.write_2d("local_diffusion/variance_err", flat(s.variance_err), bins, lags);
  file.write("local_diffusion/diffusivity", s.diffusivity);
  file.write("local_diffusion/diffusivity_err", s.diffusivity_err);
  file.write("local_diffusion/fit_start", s.fit_start);
  file.write("local_diffusion/fit_end", s.fit_end);
  file.write("local_diffusion/grains_per_origin", s.grains_per_origin);
  file.set_attribute(
      "local_diffusion", "units",
      std::string("rows: bins of the starting height y0/L_y; columns: lag_time [t_i]; msd, variance in "
                  "d^2, drift in d; diffusivity in d^2/t_i (half the variance slope over "
                  "[fit_start, fit_end] t_i); *_err: standard errors over time blocks"));
}

}  // namespace granmix::dem
