#include "dem/mixing_observer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/hdf5_file.hpp"
#include "common/mixing.hpp"
#include "dem/shear_cell.hpp"

namespace granmix::dem {

namespace {
constexpr double profile_interval_strain = 0.02;
constexpr int min_bins = 8;
}  // namespace

MixingSettings default_mixing_settings(const ShearCellParameters& params) {
  MixingSettings s;
  s.bins = std::max(min_bins, params.grains_y / 2);
  s.sample_every_steps = std::max<std::int64_t>(1, std::llround(profile_interval_strain / derive(params).strain_per_step));
  s.snapshot_strain = 0.5 * params.measure_strain;
  return s;
}

MixingObserver::MixingObserver(MixingSettings settings) : settings_(settings) {
  if (settings_.bins < 4) throw std::invalid_argument("mixing: bins must be >= 4");
  series_.bins = settings_.bins;
}

void MixingObserver::start(const ShearCell& cell) {
  const auto& p = cell.particles();
  red_.assign(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i)
    red_[static_cast<std::size_t>(p.id[i])] = p.y[i] < 0.5 * cell.box().length_y ? 1 : 0;
  start_strain_ = cell.strain();
  start_time_ = cell.time();
  series_ = MixingSeries{};
  series_.bins = settings_.bins;
  initial_variance_ = 0.0;
  sample(cell);
}

void MixingObserver::sample(const ShearCell& cell) {
  const auto& p = cell.particles();
  const auto bins = static_cast<std::size_t>(settings_.bins);
  std::vector<double> red_count(bins, 0.0), total(bins, 0.0);
  const double length_y = cell.box().length_y;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto b = std::min(bins - 1, static_cast<std::size_t>(p.y[i] / length_y * static_cast<double>(bins)));
    total[b] += 1.0;
    red_count[b] += red_[static_cast<std::size_t>(p.id[i])];
  }
  std::vector<double> profile(bins);
  for (std::size_t b = 0; b < bins; ++b) profile[b] = total[b] > 0 ? red_count[b] / total[b] : 0.5;
  if (series_.strain.empty()) initial_variance_ = common::profile_variance(profile);
  const auto fit = common::fit_mixing_width(profile, length_y);
  series_.strain.push_back(cell.strain() - start_strain_);
  series_.time.push_back(cell.time() - start_time_);
  series_.sigma2.push_back(fit.sigma2);
  series_.mixing_index.push_back(common::variance_mixing_index(profile, initial_variance_));
  series_.length_y.push_back(length_y);
  series_.profiles.insert(series_.profiles.end(), profile.begin(), profile.end());
  const double strain = series_.strain.back();
  const bool first = series_.snapshot_strain.empty();
  const bool half_way = series_.snapshot_strain.size() == 1 && strain >= settings_.snapshot_strain;
  if (first || half_way) {
    series_.snapshot_strain.push_back(strain);
    series_.snapshot_x.push_back(in_id_order(p, p.x));
    series_.snapshot_y.push_back(in_id_order(p, p.y));
  }
}

void MixingObserver::save(common::Hdf5File& file, const std::string& group) const {
  if (red_.empty()) return;
  file.write(group + "/red", std::vector<std::int64_t>(red_.begin(), red_.end()));
  file.write(group + "/strain", series_.strain);
  file.write(group + "/time", series_.time);
  file.write(group + "/sigma2", series_.sigma2);
  file.write(group + "/mixing_index", series_.mixing_index);
  file.write(group + "/profiles", series_.profiles);
  file.write(group + "/length_y", series_.length_y);
  file.write(group + "/start", std::vector<double>{start_strain_, start_time_, initial_variance_});
  file.write(group + "/snapshot_strain", series_.snapshot_strain);
  for (std::size_t k = 0; k < series_.snapshot_strain.size(); ++k) {
    file.write(group + "/snapshot_x" + std::to_string(k), series_.snapshot_x[k]);
    file.write(group + "/snapshot_y" + std::to_string(k), series_.snapshot_y[k]);
  }
}

void MixingObserver::load(const common::Hdf5File& file, const std::string& group) {
  if (!file.exists(group + "/red")) return;
  const auto red = file.read_int64(group + "/red");
  red_.assign(red.begin(), red.end());
  series_.strain = file.read_doubles(group + "/strain");
  series_.time = file.read_doubles(group + "/time");
  series_.sigma2 = file.read_doubles(group + "/sigma2");
  series_.mixing_index = file.read_doubles(group + "/mixing_index");
  series_.profiles = file.read_doubles(group + "/profiles");
  series_.length_y = file.read_doubles(group + "/length_y");
  const auto start = file.read_doubles(group + "/start");
  const std::size_t rows = series_.strain.size();
  if (start.size() != 3 || series_.profiles.size() != rows * static_cast<std::size_t>(settings_.bins) ||
      series_.sigma2.size() != rows || series_.time.size() != rows || series_.length_y.size() != rows)
    throw std::runtime_error("checkpoint " + file.path().string() + ": mixing series are inconsistent");
  series_.snapshot_strain = file.read_doubles(group + "/snapshot_strain");
  series_.snapshot_x.clear();
  series_.snapshot_y.clear();
  for (std::size_t k = 0; k < series_.snapshot_strain.size(); ++k) {
    series_.snapshot_x.push_back(file.read_doubles(group + "/snapshot_x" + std::to_string(k)));
    series_.snapshot_y.push_back(file.read_doubles(group + "/snapshot_y" + std::to_string(k)));
    if (series_.snapshot_x.back().size() != red_.size() || series_.snapshot_y.back().size() != red_.size())
      throw std::runtime_error("checkpoint " + file.path().string() + ": mixing snapshot has the wrong size");
  }
  start_strain_ = start[0];
  start_time_ = start[1];
  initial_variance_ = start[2];
}

void MixingObserver::write_results(common::Hdf5File& file) const {
  if (series_.strain.empty()) return;
  file.write("mixing/strain", series_.strain);
  file.write("mixing/time", series_.time);
  file.write("mixing/sigma2", series_.sigma2);
  file.write("mixing/mixing_index", series_.mixing_index);
  file.write("mixing/length_y", series_.length_y);
  file.write_2d("mixing/profiles", series_.profiles, series_.strain.size(), static_cast<std::size_t>(settings_.bins));
  file.write("mixing/red", std::vector<std::int64_t>(red_.begin(), red_.end()));
  for (std::size_t k = 0; k < series_.snapshot_strain.size(); ++k) {
    const std::string name = "mixing/snapshots/" + std::to_string(k);
    std::vector<double> xyz(3 * red_.size());
    for (std::size_t i = 0; i < red_.size(); ++i) {
      xyz[3 * i] = series_.snapshot_x[k][i];
      xyz[3 * i + 1] = series_.snapshot_y[k][i];
      xyz[3 * i + 2] = 0.0;
    }
    file.write_2d(name + "/position", xyz, red_.size(), 3);
    file.set_attribute(name, "strain", series_.snapshot_strain[k]);
  }
  file.set_attribute("mixing", "units", std::string("profiles: red fraction per bin of y/L_y (rows: strain); sigma2 in d^2"));
}

}  // namespace granmix::dem
