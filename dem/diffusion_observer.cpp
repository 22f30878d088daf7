#include "dem/diffusion_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "closure/paper_law.hpp"
#include "common/hdf5_file.hpp"
#include "dem/counting_sort.hpp"
#include "dem/diffusion_analysis.hpp"
#include "dem/shear_cell.hpp"

namespace granmix::dem {

namespace {
// Paper eq 8 (closure/paper_law.hpp): only used to choose the sampling, never as a result.
double paper_psi_estimate(double inertial_number, double cohesion_number) {
  return closure::paper::persistence_time(inertial_number, cohesion_number);
}
// Samples per estimated Ψ: resolves the VACF's decay (trapezoid error ≲ 1% of Ψ).
constexpr double samples_per_psi = 50.0;
// The MSD must reach well past the ballistic regime: at least 5 strains and 40 Ψ.
constexpr double min_msd_reach_strain = 5.0;
constexpr double min_msd_reach_psi = 40.0;
// Einstein fit window starts once the motion is diffusive: after 10 Ψ and at least one strain.
constexpr double fit_start_psi = 10.0;
constexpr double fit_start_strain = 1.0;
}  // namespace

DiffusionSettings default_diffusion_settings(const ShearCellParameters& params) {
  const auto derived = derive(params);
  DiffusionSettings s;
  const double psi = paper_psi_estimate(params.inertial_number, params.cohesion_number);
  s.sample_every_steps = std::max<std::int64_t>(1, std::llround(psi / samples_per_psi / derived.time_step));
  const double interval = static_cast<double>(s.sample_every_steps) * derived.time_step;
  const double strain_time = 1.0 / derived.shear_rate;
  double reach = std::max(min_msd_reach_strain * strain_time, min_msd_reach_psi * psi);
  reach = std::min(reach, 0.5 * params.measure_strain * strain_time);
  const double reach_samples = std::max(reach / interval, static_cast<double>(s.points_per_level));
  s.levels = 1 + static_cast<int>(std::ceil(std::log2(reach_samples / (s.points_per_level - 1))));
  s.levels = std::max(s.levels, 1);
  s.expected_samples =
      std::max<std::int64_t>(1, std::llround(params.measure_strain / derived.strain_per_step /
                                             static_cast<double>(s.sample_every_steps)));
  return s;
}

DiffusionObserver::DiffusionObserver(const ShearCellParameters& params, DiffusionSettings settings)
    : params_(params), settings_(settings) {
  if (settings_.error_blocks < 2) throw std::invalid_argument("diffusion: error_blocks must be >= 2");
  velocity_sums_.assign(static_cast<std::size_t>(settings_.error_blocks) * 4, 0.0);
  velocity_counts_.assign(static_cast<std::size_t>(settings_.error_blocks), 0.0);
}

double DiffusionObserver::sample_interval_time() const {
  return static_cast<double>(settings_.sample_every_steps) * derive(params_).time_step;
}

void DiffusionObserver::ensure_correlators(std::size_t grains) {
  if (msd_y_) return;
  auto make = [&](CorrelationKind kind) {
    return std::make_unique<MultipleTauCorrelator>(grains, settings_.points_per_level, settings_.levels, kind,
                                                   settings_.error_blocks);
  };
  msd_y_ = make(CorrelationKind::squared_difference);
  msd_x_ = make(CorrelationKind::squared_difference);
  vacf_y_ = make(CorrelationKind::product);
  vacf_x_ = make(CorrelationKind::product);
  scratch_.resize(4 * grains);  // y_unwrapped, x_nonaffine, v_y, u_x in id order
}

void DiffusionObserver::start(const ShearCell& cell) {
  msd_y_.reset();
  ensure_correlators(cell.particles().size());
  std::fill(velocity_sums_.begin(), velocity_sums_.end(), 0.0);
  std::fill(velocity_counts_.begin(), velocity_counts_.end(), 0.0);
  samples_ = 0;
  sample(cell);  // the origin of every trajectory
}

void DiffusionObserver::sample(const ShearCell& cell) {
  const auto& p = cell.particles();
  const std::size_t n = p.size();
  const int block = static_cast<int>(std::min<std::int64_t>(
      settings_.error_blocks - 1, samples_ * settings_.error_blocks / settings_.expected_samples));
  ++samples_;
  // The correlators' channels are grains by id (storage slots change when the cell re-sorts them).
  double* y_unwrapped = scratch_.data();
  double* x_nonaffine = y_unwrapped + n;
  double* vy = x_nonaffine + n;
  double* ux = vy + n;
  // The four correlators are independent: on a team each thread feeds its own (thread t those t, t + T,
  // …), so their sums are those of one thread bit for bit. In a 10⁴-grain run they are ~2.5% of one
  // thread's time, which the other threads would otherwise spend waiting (2026-12-22,
  // docs/dem-validation.md).
  // The grains are gathered into id order on the team too, each thread a share of the slots (mostly its
  // own block's, already in its core's cache): on one thread while the other waited, the gather was 0.4%
  // of a two-thread run (perf, 2026-12-25). The velocity sums are the fifth task, over id order, so they
  // do not depend on the split either.
  MultipleTauCorrelator* const correlators[] = {msd_y_.get(), msd_x_.get(), vacf_y_.get(), vacf_x_.get()};
  const double* const inputs[] = {y_unwrapped, x_nonaffine, vy, ux};
  constexpr int correlator_count = 4;
  const int threads =
      n >= settings_.min_grains_to_share ? std::min(cell.parameters().threads, correlator_count) : 1;
  double sum_uy = 0, sum_uy2 = 0, sum_ux = 0, sum_ux2 = 0;
  on_threads(threads, [&](int t) {
    const std::size_t first_slot = chunk_begin(n, threads, t), end_slot = chunk_begin(n, threads, t + 1);
    for (std::size_t k = first_slot; k < end_slot; ++k) {
      const auto id = static_cast<std::size_t>(p.id[k]);
      y_unwrapped[id] = cell.unwrapped_y(k);
      x_nonaffine[id] = cell.nonaffine_x(k);
      vy[id] = p.vy[k];
      ux[id] = p.vx[k] - cell.box().streaming_velocity(p.y[k]);
    }
#pragma omp barrier
    for (int task = t; task <= correlator_count; task += threads) {
      if (task < correlator_count) {
        correlators[task]->add({inputs[task], n}, block);
        continue;
      }
      for (std::size_t id = 0; id < n; ++id) {
        sum_uy += vy[id];
        sum_uy2 += vy[id] * vy[id];
        sum_ux += ux[id];
        sum_ux2 += ux[id] * ux[id];
      }
    }
  });
  double* sums = velocity_sums_.data() + 4 * static_cast<std::size_t>(block);
  sums[0] += sum_uy;
  sums[1] += sum_uy2;
  sums[2] += sum_ux;
  sums[3] += sum_ux2;
  velocity_counts_[static_cast<std::size_t>(block)] += static_cast<double>(n);
}

namespace {

struct DirectionInputs {
  std::vector<double> lag_time;
  std::vector<double> msd, vacf_raw;
  double mean_v = 0, mean_v2 = 0;
};

// δv, normalised VACF, Ψ, D_GK from one set of sums.
void velocity_statistics(const DirectionInputs& in, double& delta_v, std::vector<double>& vacf,
                         CorrelationIntegral& psi) {
  const double variance = in.mean_v2 - in.mean_v * in.mean_v;
  delta_v = std::sqrt(std::max(variance, 0.0));
  vacf.resize(in.vacf_raw.size());
  for (std::size_t k = 0; k < vacf.size(); ++k) vacf[k] = (in.vacf_raw[k] - in.mean_v * in.mean_v) / variance;
  psi = integrate_to_first_zero(in.lag_time, vacf);
}

}  // namespace

DiffusionSummary DiffusionObserver::summary() const {
  if (!msd_y_ || samples_ < 2) throw std::runtime_error("diffusion: no samples were taken");
  DiffusionSummary out;
  const double interval = sample_interval_time();
  const double shear_rate = derive(params_).shear_rate;
  out.shear_rate = shear_rate;
  auto to_time = [&](std::vector<double> lags) {
    for (auto& l : lags) l *= interval;
    return lags;
  };
  const auto lag_time = to_time(msd_y_->lags());
  const auto vacf_lag_time = to_time(vacf_y_->lags());

  // Velocity means per block and overall.
  const int blocks = settings_.error_blocks;
  auto block_means = [&](int b, int component) {
    const double count = velocity_counts_[static_cast<std::size_t>(b)];
    return count > 0
               ? velocity_sums_[4 * static_cast<std::size_t>(b) + static_cast<std::size_t>(component)] / count
               : std::nan("");
  };
  auto overall_mean = [&](int component) {
    double sum = 0, count = 0;
    for (int b = 0; b < blocks; ++b) {
      sum += velocity_sums_[4 * static_cast<std::size_t>(b) + static_cast<std::size_t>(component)];
      count += velocity_counts_[static_cast<std::size_t>(b)];
    }
    return sum / count;
  };

  // First pass (y): Ψ sets the Einstein fit window for both directions.
  DirectionInputs y_in{vacf_lag_time, msd_y_->mean(), vacf_y_->mean(), overall_mean(0), overall_mean(1)};
  CorrelationIntegral psi_y;
  velocity_statistics(y_in, out.y.delta_v, out.y.vacf, psi_y);
  const double max_lag = lag_time.empty() ? 0.0 : lag_time.back();
  out.fit_window_start = std::max(fit_start_psi * psi_y.integral, fit_start_strain / shear_rate);
  out.fit_window_end = max_lag;
  if (out.fit_window_end < 2.0 * out.fit_window_start) {
    out.fit_window_short = true;
    out.fit_window_start = 0.5 * out.fit_window_end;
  }

  auto fill = [&](DirectionalDiffusion& d, const MultipleTauCorrelator& msd,
                  const MultipleTauCorrelator& vacf, int component) {
    DirectionInputs in{vacf_lag_time, msd.mean(), vacf.mean(), overall_mean(component),
                       overall_mean(component + 1)};
    CorrelationIntegral psi;
    velocity_statistics(in, d.delta_v, d.vacf, psi);
    d.lag_time = lag_time;
    d.msd = in.msd;
    d.psi = psi.integral;
    d.psi_cutoff = psi.cutoff;
    d.psi_reached_zero = psi.reached_zero;
    d.D_einstein = einstein_diffusivity(lag_time, d.msd, out.fit_window_start, out.fit_window_end);
    d.D_green_kubo = d.delta_v * d.delta_v * d.psi;
    // Errors from the spread of per-block estimates.
    std::vector<double> dv(static_cast<std::size_t>(blocks)), ps(dv.size()), de(dv.size()), dg(dv.size());
    for (int b = 0; b < blocks; ++b) {
      DirectionInputs bin{vacf_lag_time, msd.block_mean(b), vacf.block_mean(b), block_means(b, component),
                          block_means(b, component + 1)};
      const auto k = static_cast<std::size_t>(b);
      if (!std::isfinite(bin.mean_v) || bin.vacf_raw.empty() || !std::isfinite(bin.vacf_raw.front())) {
        dv[k] = ps[k] = de[k] = dg[k] = std::nan("");
        continue;
      }
      // Lags a block has not seen are NaN: stop the VACF there.
      std::size_t usable = 0;
      while (usable < bin.vacf_raw.size() && std::isfinite(bin.vacf_raw[usable])) ++usable;
      bin.vacf_raw.resize(usable);
      bin.lag_time.resize(usable);
      std::vector<double> block_vacf;
      CorrelationIntegral block_psi;
      velocity_statistics(bin, dv[k], block_vacf, block_psi);
      ps[k] = block_psi.integral;
      dg[k] = dv[k] * dv[k] * ps[k];
      try {
        de[k] = einstein_diffusivity(lag_time, bin.msd, out.fit_window_start, out.fit_window_end);
      } catch (const std::invalid_argument&) {
        de[k] = std::nan("");
      }
    }
    d.delta_v_err = block_estimate(dv).error;
    d.psi_err = block_estimate(ps).error;
    d.D_einstein_err = block_estimate(de).error;
    d.D_green_kubo_err = block_estimate(dg).error;
  };
  fill(out.y, *msd_y_, *vacf_y_, 0);
  fill(out.x, *msd_x_, *vacf_x_, 2);
  return out;
}

void DiffusionObserver::save(common::Hdf5File& file, const std::string& group) const {
  if (!msd_y_) return;
  msd_y_->save(file, group + "/msd_y");
  msd_x_->save(file, group + "/msd_x");
  vacf_y_->save(file, group + "/vacf_y");
  vacf_x_->save(file, group + "/vacf_x");
  file.write(group + "/velocity_sums", velocity_sums_);
  file.write(group + "/velocity_counts", velocity_counts_);
  file.write(group + "/samples", std::vector<std::int64_t>{samples_});
}

void DiffusionObserver::load(const common::Hdf5File& file, const std::string& group) {
  if (!file.exists(group + "/samples")) return;  // saved before measurement started
  const auto n = static_cast<std::size_t>(file.shape(group + "/msd_y/buffer").at(0)) /
                 static_cast<std::size_t>(settings_.points_per_level * settings_.levels);
  msd_y_.reset();
  ensure_correlators(n);
  msd_y_->load(file, group + "/msd_y");
  msd_x_->load(file, group + "/msd_x");
  vacf_y_->load(file, group + "/vacf_y");
  vacf_x_->load(file, group + "/vacf_x");
  velocity_sums_ = file.read_doubles(group + "/velocity_sums");
  velocity_counts_ = file.read_doubles(group + "/velocity_counts");
  if (velocity_sums_.size() != 4 * static_cast<std::size_t>(settings_.error_blocks) ||
      velocity_counts_.size() != static_cast<std::size_t>(settings_.error_blocks))
    throw std::runtime_error("checkpoint " + file.path().string() + ": diffusion sums have the wrong size");
  samples_ = file.read_int64(group + "/samples").at(0);
}

void DiffusionObserver::write_results(common::Hdf5File& file) const {
  if (!msd_y_ || samples_ < 2) return;
  const auto s = summary();
  file.write("msd/lag", s.y.lag_time);
  file.write("msd/value", s.y.msd);
  file.write("msd/value_x", s.x.msd);
  std::vector<double> vacf_lag = vacf_y_->lags();
  for (auto& l : vacf_lag) l *= sample_interval_time();
  file.write("vacf/lag", vacf_lag);
  file.write("vacf/value", s.y.vacf);
  file.write("vacf/value_x", s.x.vacf);
  file.set_attribute("msd", "fit_window_start", s.fit_window_start);
  file.set_attribute("msd", "fit_window_end", s.fit_window_end);
  file.set_attribute("msd", "units",
                     std::string("lag in t_i, value in d^2 (y: unwrapped; x: relative to the mean flow)"));
  file.set_attribute("vacf", "psi", s.y.psi);
  file.set_attribute("vacf", "psi_cutoff", s.y.psi_cutoff);
  file.set_attribute("vacf", "units", std::string("lag in t_i, value normalised: C(0) = 1"));
}

}  // namespace granmix::dem
