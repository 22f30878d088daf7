#include "dem/shear_run.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "common/hdf5_file.hpp"
#include "common/output_dir.hpp"
#include "common/xdmf.hpp"
#include "dem/breakdown.hpp"

namespace granmix::dem {

namespace {

// Grain positions are checked for NaN and escape every this many steps (the per-step overlap and
// stress checks catch most breakdowns at once; this catches isolated grains).
constexpr std::int64_t sanity_check_every_steps = 1000;

// Most steps one ShearCell::advance call fuses: a stop request (SIGINT/SIGTERM, which checkpoints) is
// seen between calls, so this bounds its delay (64 steps of 10⁶ grains: ~2 s), and keeps 98% of the
// fusion's gain (one unfused kick per 64 steps).
constexpr std::int64_t max_fused_steps = 64;

// Steps from `count` to the next multiple of `every` (every ≥ 1, count ≥ 0): 1 .. every.
std::int64_t until_multiple(std::int64_t count, std::int64_t every) {
  return every - count % every;
}

// Progress reports per run.
constexpr std::int64_t progress_reports = 200;

std::int64_t steps_for(double amount, double per_step) {
  return std::max<std::int64_t>(0, std::llround(amount / per_step));
}

}  // namespace

const char* to_string(RunPhase phase) {
  return common::enum_name<RunPhase>(run_phase_names, phase);
}

void TimeSeries::append(const CellMeasures& m, RunPhase run_phase) {
  time.push_back(m.time);
  strain.push_back(m.strain);
  phase.push_back(static_cast<double>(run_phase));
  sigma_xx.push_back(m.stress.xx);
  sigma_xy.push_back(m.stress.xy);
  sigma_yx.push_back(m.stress.yx);
  sigma_yy.push_back(m.stress.yy);
  packing_fraction.push_back(m.packing_fraction);
  length_y.push_back(m.length_y);
  coordination.push_back(m.coordination);
  kinetic_energy.push_back(m.kinetic_energy);
  rotational_energy.push_back(m.rotational_energy);
  elastic_energy.push_back(m.elastic_energy);
}

namespace {

// The named columns of a time series, in one place for checkpoint and results I/O.
template <typename Series, typename F>
void for_each_column(Series& s, F&& f) {
  f("time", s.time);
  f("strain", s.strain);
  f("phase", s.phase);
  f("sigma_xx", s.sigma_xx);
  f("sigma_xy", s.sigma_xy);
  f("sigma_yx", s.sigma_yx);
  f("sigma_yy", s.sigma_yy);
  f("packing_fraction", s.packing_fraction);
  f("length_y", s.length_y);
  f("coordination", s.coordination);
  f("kinetic_energy", s.kinetic_energy);
  f("rotational_energy", s.rotational_energy);
  f("elastic_energy", s.elastic_energy);
}

}  // namespace

ShearRun::ShearRun(const ShearCellParameters& params) : cell_(params) {
  sample_every_steps_ =
      std::max<std::int64_t>(1, steps_for(params.sample_strain, cell_.derived().strain_per_step));
  checkpoint_every_steps_ =
      std::max<std::int64_t>(1, steps_for(params.checkpoint_strain, cell_.derived().strain_per_step));
  phase_start_step_ = 0;
}

ShearRun::ShearRun(const ShearCellParameters& params, const std::filesystem::path& checkpoint)
    : ShearRun(params) {
  resumed_from_ = checkpoint;
  common::Hdf5File file(checkpoint, common::Hdf5File::Mode::read_only);
  const auto saved_dt = file.read_double_attribute("/", "time_step");
  if (saved_dt != cell_.time_step())
    throw std::runtime_error(
        fmt::format("checkpoint {} was written with time step {}, these parameters give {}",
                    checkpoint.string(), saved_dt, cell_.time_step()));
  cell_.load(file, "cell");
  const auto phase = file.read_int64_attribute("/", "phase");
  if (phase < static_cast<int>(RunPhase::preparation) || phase > static_cast<int>(RunPhase::finished))
    throw std::invalid_argument(checkpoint.string() + ": attribute phase = " + std::to_string(phase) +
                                " is invalid (damaged file?); valid range: 0..3");
  phase_ = static_cast<RunPhase>(phase);
  phase_start_step_ = file.read_int64_attribute("/", "phase_start_step");
  wall_seconds_ = file.read_double_attribute("/", "wall_seconds");
  for_each_column(series_, [&](const char* name, std::vector<double>& column) {
    column = file.read_doubles(std::string("series/") + name);
  });
  if (file.exists("run/velocity_profile_sum")) {
    velocity_profile_sum_ = file.read_doubles("run/velocity_profile_sum");
    velocity_profile_samples_ = file.read_int64("run/velocity_profile_samples").at(0);
    if (velocity_profile_sum_.size() != static_cast<std::size_t>(velocity_profile_bins))
      throw std::runtime_error("checkpoint " + checkpoint.string() + ": velocity profile has the wrong size");
  }
  const std::size_t rows = series_.time.size();
  for_each_column(series_, [&](const char* name, std::vector<double>& column) {
    if (column.size() != rows)
      throw std::runtime_error(fmt::format("checkpoint {}: series/{} has {} rows, expected {}",
                                           checkpoint.string(), name, column.size(), rows));
  });
}

void ShearRun::add_observer(std::unique_ptr<Observer> observer) {
  if (!resumed_from_.empty()) {
    common::Hdf5File file(resumed_from_, common::Hdf5File::Mode::read_only);
    observer->load(file, "observers/" + observer->name());
  }
  observers_.push_back(std::move(observer));
}

double ShearRun::phase_end() const {
  const auto& params = cell_.parameters();
  const double per_step = cell_.derived().strain_per_step;
  switch (phase_) {
    case RunPhase::preparation:
      return static_cast<double>(phase_start_step_ + steps_for(params.preparation_time, cell_.time_step()));
    case RunPhase::transient:
      return static_cast<double>(phase_start_step_ + steps_for(params.transient_strain, per_step));
    case RunPhase::measurement:
      return static_cast<double>(phase_start_step_ + steps_for(params.measure_strain, per_step));
    case RunPhase::finished:
      break;
  }
  return static_cast<double>(cell_.steps());
}

void ShearRun::enter_next_phase() {
  phase_start_step_ = cell_.steps();
  switch (phase_) {
    case RunPhase::preparation:
      cell_.start_shearing();
      phase_ = RunPhase::transient;
      break;
    case RunPhase::transient:
      phase_ = RunPhase::measurement;
      for (auto& observer : observers_) observer->start(cell_);
      break;
    case RunPhase::measurement:
    case RunPhase::finished:
      phase_ = RunPhase::finished;
      break;
  }
}

void ShearRun::take_samples() {
  const std::int64_t since_start = cell_.steps() - phase_start_step_;
  if (since_start % sample_every_steps_ == 0) {
    series_.append(cell_.measure(), phase_);
    if (phase_ == RunPhase::measurement) {
      const auto& p = cell_.particles();
      const auto& box = cell_.box();
      std::vector<double> sum(velocity_profile_bins, 0.0), count(velocity_profile_bins, 0.0);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const int b = std::min(velocity_profile_bins - 1,
                               static_cast<int>(p.y[i] / box.length_y * velocity_profile_bins));
        sum[static_cast<std::size_t>(b)] += p.vx[i];
        count[static_cast<std::size_t>(b)] += 1.0;
      }
      for (int b = 0; b < velocity_profile_bins; ++b) {
        const auto k = static_cast<std::size_t>(b);
        if (count[k] > 0) velocity_profile_sum_[k] += sum[k] / count[k] / box.velocity_jump();
      }
      ++velocity_profile_samples_;
    }
  }
  if (phase_ != RunPhase::measurement) return;
  for (auto& observer : observers_)
    if (since_start % observer->sample_every_steps() == 0) observer->sample(cell_);
}

RunProgress ShearRun::progress() const {
  const auto& params = cell_.parameters();
  RunProgress p;
  p.phase = phase_;
  p.strain = cell_.strain();
  p.total_strain = params.transient_strain + params.measure_strain;
  p.time = cell_.time();
  const double prep_steps = static_cast<double>(steps_for(params.preparation_time, cell_.time_step()));
  p.preparation_fraction = phase_ == RunPhase::preparation && prep_steps > 0
                               ? static_cast<double>(cell_.steps()) / prep_steps
                               : 1.0;
  return p;
}

bool ShearRun::advance(const Callbacks& callbacks, const std::atomic<bool>* stop, std::int64_t max_steps) {
  // The wall time so far goes into wall_seconds_ before each checkpoint too, so a run killed after one
  // and resumed counts the time it had run (not only the last process's).
  auto accounted_until = std::chrono::steady_clock::now();
  auto account_wall = [&] {
    const auto now = std::chrono::steady_clock::now();
    wall_seconds_ += std::chrono::duration<double>(now - accounted_until).count();
    accounted_until = now;
  };
  const auto& params = cell_.parameters();
  const std::int64_t total_steps =
      steps_for(params.preparation_time, cell_.time_step()) +
      steps_for(params.transient_strain + params.measure_strain, cell_.derived().strain_per_step);
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / progress_reports);
  std::int64_t done = 0;
  try {
    while (phase_ != RunPhase::finished) {
      if (static_cast<double>(cell_.steps()) >= phase_end()) {
        enter_next_phase();
        continue;
      }
      if ((stop && stop->load(std::memory_order_relaxed)) || done >= max_steps) {
        account_wall();
        return false;
      }
      // Steps up to the next thing that reads the state (a sample, a check, a checkpoint, a report,
      // the phase's end, the caller's limit) run as one call, so the cell fuses their half kicks.
      const std::int64_t now = cell_.steps();
      const std::int64_t since_start = now - phase_start_step_;
      std::int64_t chunk =
          std::min({max_fused_steps, max_steps - done, until_multiple(since_start, sample_every_steps_)});
      chunk = std::min(chunk, static_cast<std::int64_t>(std::ceil(phase_end())) - now);
      chunk = std::min(chunk, until_multiple(now, sanity_check_every_steps));
      if (phase_ == RunPhase::measurement)
        for (const auto& observer : observers_)
          chunk = std::min(chunk, until_multiple(since_start, observer->sample_every_steps()));
      if (callbacks.checkpoint) chunk = std::min(chunk, until_multiple(now, checkpoint_every_steps_));
      if (callbacks.progress) chunk = std::min(chunk, until_multiple(now, progress_every));
      chunk = std::max<std::int64_t>(chunk, 1);
      cell_.advance(chunk);
      done += chunk;
      steps_in_this_process_ += chunk;
      take_samples();
      if (cell_.steps() % sanity_check_every_steps == 0) cell_.check_sanity();
      if (callbacks.checkpoint && cell_.steps() % checkpoint_every_steps_ == 0) {
        account_wall();
        callbacks.checkpoint();
      }
      if (callbacks.progress && cell_.steps() % progress_every == 0) callbacks.progress(progress());
    }
  } catch (...) {
    account_wall();
    throw;
  }
  cell_.check_sanity();
  account_wall();
  if (callbacks.progress) callbacks.progress(progress());
  return true;
}

void ShearRun::save_checkpoint(const std::filesystem::path& path) const {
  common::write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    common::Hdf5File file(temporary, common::Hdf5File::Mode::create_truncate);
    cell_.save(file, "cell");
    file.set_attribute("/", "time_step", cell_.time_step());
    file.set_attribute("/", "phase", static_cast<std::int64_t>(phase_));
    file.set_attribute("/", "phase_start_step", phase_start_step_);
    file.set_attribute("/", "wall_seconds", wall_seconds_);
    auto& series = const_cast<TimeSeries&>(series_);
    for_each_column(series, [&](const char* name, std::vector<double>& column) {
      file.write(std::string("series/") + name, column);
    });
    file.write("run/velocity_profile_sum", velocity_profile_sum_);
    file.write("run/velocity_profile_samples", std::vector<std::int64_t>{velocity_profile_samples_});
    for (const auto& observer : observers_) observer->save(file, "observers/" + observer->name());
  });
}

void ShearRun::write_results(const std::filesystem::path& path) const {
  common::write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    common::Hdf5File file(temporary, common::Hdf5File::Mode::create_truncate);
    auto& series = const_cast<TimeSeries&>(series_);
    for_each_column(series, [&](const char* name, std::vector<double>& column) {
      file.write(std::string("timeseries/") + name, column);
    });
    // Grains in id order (final/id is then 0..N−1), the order mixing/red and the snapshots use.
    const auto& p = cell_.particles();
    const std::size_t n = p.size();
    std::vector<std::int64_t> ids(n);
    for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<std::int64_t>(i);
    file.write("final/id", ids);
    const auto x = in_id_order(p, p.x), y = in_id_order(p, p.y), vx = in_id_order(p, p.vx),
               vy = in_id_order(p, p.vy);
    std::vector<double> xyz(3 * n), velocity(3 * n), diameter = in_id_order(p, p.radius);
    for (std::size_t i = 0; i < n; ++i) {
      xyz[3 * i] = x[i];
      xyz[3 * i + 1] = y[i];
      xyz[3 * i + 2] = 0.0;
      velocity[3 * i] = vx[i];
      velocity[3 * i + 1] = vy[i];
      velocity[3 * i + 2] = 0.0;
      diameter[i] *= 2.0;
    }
    file.write_2d("final/position", xyz, n, 3);
    file.write_2d("final/velocity", velocity, n, 3);
    file.write("final/diameter", diameter);
    file.write("final/omega", in_id_order(p, p.omega));
    std::vector<double> unwrapped;
    to_id_order(
        p, [&](std::size_t k) { return cell_.unwrapped_x(k); }, unwrapped);
    file.write("final/x_unwrapped", unwrapped);
    to_id_order(
        p, [&](std::size_t k) { return cell_.unwrapped_y(k); }, unwrapped);
    file.write("final/y_unwrapped", unwrapped);
    const auto& box = cell_.box();
    file.set_attribute("final", "length_x", box.length_x);
    file.set_attribute("final", "length_y", box.length_y);
    file.set_attribute("final", "shear_offset", box.shear_offset);
    file.set_attribute("final", "time", cell_.time());
    file.set_attribute("final", "strain", cell_.strain());
    for (const auto& observer : observers_) observer->write_results(file);
  });
}

RheologySummary ShearRun::rheology() const {
  std::vector<double> friction, phi, z, syy, asym, ly;
  for (std::size_t k = 0; k < series_.size(); ++k) {
    if (series_.phase[k] != static_cast<double>(RunPhase::measurement)) continue;
    friction.push_back(-series_.sigma_xy[k] / series_.sigma_yy[k]);
    phi.push_back(series_.packing_fraction[k]);
    z.push_back(series_.coordination[k]);
    syy.push_back(series_.sigma_yy[k]);
    asym.push_back(series_.sigma_xy[k] - series_.sigma_yx[k]);
    ly.push_back(series_.length_y[k]);
  }
  if (friction.empty())
    throw std::runtime_error("no measurement samples: the run has not reached measurement");
  RheologySummary r{common::block_average(friction),
                    common::block_average(phi),
                    common::block_average(z),
                    common::block_average(syy),
                    common::block_average(asym),
                    common::block_average(ly),
                    {},
                    0.0,
                    0.0,
                    true};
  if (velocity_profile_samples_ > 0) {
    for (double v : velocity_profile_sum_)
      r.velocity_profile.push_back(v / static_cast<double>(velocity_profile_samples_));
    // Local rates between neighbouring bins, and across the periodic boundary (which adds the jump 1).
    r.local_shear_rate_min = 1e300;
    r.local_shear_rate_max = -1e300;
    for (int b = 0; b < velocity_profile_bins; ++b) {
      const double upper = b + 1 < velocity_profile_bins ? r.velocity_profile[static_cast<std::size_t>(b + 1)]
                                                         : r.velocity_profile.front() + 1.0;
      const double rate = (upper - r.velocity_profile[static_cast<std::size_t>(b)]) * velocity_profile_bins;
      r.local_shear_rate_min = std::min(r.local_shear_rate_min, rate);
      r.local_shear_rate_max = std::max(r.local_shear_rate_max, rate);
    }
    r.homogeneous = r.local_shear_rate_min >= homogeneous_shear_rate_min &&
                    r.local_shear_rate_max <= homogeneous_shear_rate_max;
  }
  return r;
}

void write_grains_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name, std::size_t grains,
                       double time) {
  auto dataset = [&](const char* name) { return h5_name + ":/final/" + name; };
  common::XdmfGrid g;
  g.name = "grains";
  g.time = time;
  g.points = {{grains, 3}, dataset("position")};
  g.attributes = {{"diameter", "Scalar", "Node", {{grains}, dataset("diameter")}},
                  {"velocity", "Vector", "Node", {{grains, 3}, dataset("velocity")}},
                  {"omega", "Scalar", "Node", {{grains}, dataset("omega")}}};
  common::write_xdmf(xdmf_path, {g});
}

}  // namespace granmix::dem
