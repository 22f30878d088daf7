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
constexpr double max_recolour_strain = 4.0;
// Standard error of the mean of the finite values in `values` (NaN with fewer than 2).
double standard_error(const std::vector<double>& values, double mean) {
  double sum = 0.0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += (v - mean) * (v - mean);
      ++n;
    }
  return n > 1 ? std::sqrt(sum / (n - 1) / n) : std::nan("");
}
double finite_mean(const std::vector<double>& values) {
  double sum = 0.0;
  int n = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  return n > 0 ? sum / n : std::nan("");
}
// Minimum image of a height difference in a periodic cell of height h.
double periodic_offset(double dy, double h) {
  return dy - h * std::nearbyint(dy / h);
}
}  // namespace

MixingSettings default_mixing_settings(const ShearCellParameters& params) {
  MixingSettings s;
  s.bins = std::max(min_bins, params.grains_y / 2);
  const double strain_per_step = derive(params).strain_per_step;
  s.sample_every_steps = std::max<std::int64_t>(1, std::llround(profile_interval_strain / strain_per_step));
  const double interval = static_cast<double>(s.sample_every_steps) * strain_per_step;
  // Runs shorter than two colourings keep one colouring over the whole measurement: a shorter one
  // would end before its Fickian window is long enough to fit.
  const double recolour =
      params.measure_strain < 2.0 * max_recolour_strain ? params.measure_strain : max_recolour_strain;
  s.records_per_colouring = std::max(4, static_cast<int>(std::floor(recolour / interval + 1e-9)));
  s.colourings = std::max(
      1, static_cast<int>(std::floor(params.measure_strain / (s.records_per_colouring * interval) + 1e-9)));
  s.snapshot_strain = 0.5 * params.measure_strain;
  return s;
}

MixingObserver::MixingObserver(MixingSettings settings) : settings_(settings) {
  if (settings_.bins < 4) throw std::invalid_argument("mixing: bins must be >= 4");
  if (settings_.records_per_colouring < 2)
    throw std::invalid_argument("mixing: records_per_colouring must be >= 2");
  if (settings_.colourings < 1) throw std::invalid_argument("mixing: colourings must be >= 1");
  if (settings_.stripes < 1 || settings_.stripes > 100)
    throw std::invalid_argument("mixing: stripes must be in [1, 100]");
  if (settings_.phases < 1 || settings_.phases > 8)
    throw std::invalid_argument("mixing: phases must be in [1, 8]");
  if (!(settings_.stripe_width > 0.0 && settings_.stripe_width * settings_.stripes <= 1.0))
    throw std::invalid_argument("mixing: stripes must not overlap (stripes × stripe_width ≤ 1)");
}

int MixingObserver::finished_colourings() const {
  return colouring_ + (record_ == settings_.records_per_colouring ? 1 : 0);
}

void MixingObserver::colour(const ShearCell& cell) {
  const auto& p = cell.particles();
  const std::size_t n = p.size();
  const double height = cell.box().length_y;
  red_.assign(n, 0);
  stripe_.assign(n, -1);
  start_offset_.assign(n, 0.0);
  start_y_unwrapped_.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    std::uint8_t red = 0;
    for (int phase = 0; phase < settings_.phases; ++phase) {
      const double above_start = p.y[k] - red_phase_start(phase) * height;
      const double position = above_start - height * std::floor(above_start / height);  // in [0, L_y)
      if (position < 0.5 * height) red |= static_cast<std::uint8_t>(1u << phase);
    }
    red_[id] = red;
    start_y_unwrapped_[id] = cell.unwrapped_y(k);
    for (int s = 0; s < settings_.stripes; ++s) {
      const double offset = periodic_offset(p.y[k] - stripe_centre(s) * height, height);
      if (std::abs(offset) < 0.5 * settings_.stripe_width * height) {
        stripe_[id] = static_cast<std::int8_t>(s);
        start_offset_[id] = offset;
      }
    }
  }
  record_ = 0;
}

void MixingObserver::start(const ShearCell& cell) {
  const auto records = static_cast<std::size_t>(settings_.colourings) *
                       static_cast<std::size_t>(settings_.records_per_colouring);
  const auto stripes = static_cast<std::size_t>(settings_.stripes),
             bins = static_cast<std::size_t>(settings_.bins);
  const auto phases = static_cast<std::size_t>(settings_.phases);
  sigma2_.assign(records * phases, std::nan(""));
  mixing_index_.assign(records * phases, std::nan(""));
  initial_variance_.assign(phases, 0.0);
  stripe_variance_.assign(records * stripes, std::nan(""));
  stripe_drift_.assign(records * stripes, std::nan(""));
  profile_sum_.assign(static_cast<std::size_t>(settings_.records_per_colouring) * bins, 0.0);
  stripe_profile_sum_.assign(static_cast<std::size_t>(settings_.records_per_colouring) * stripes * bins, 0.0);
  record_strain_.assign(static_cast<std::size_t>(settings_.records_per_colouring), 0.0);
  colouring_ = 0;
  unconverged_fits_ = 0;
  snapshot_strain_.clear();
  snapshot_length_y_.clear();
  snapshot_x_.clear();
  snapshot_y_.clear();
  colour(cell);
  first_red_.resize(red_.size());
  for (std::size_t i = 0; i < red_.size(); ++i) first_red_[i] = red_[i] & 1u;  // phase 0: red below L_y/2
  colouring_start_strain_ = cell.strain();
  measurement_start_strain_ = cell.strain();
  sample(cell);
}

void MixingObserver::sample(const ShearCell& cell) {
  const auto& p = cell.particles();
  const double strain_since_start = cell.strain() - measurement_start_strain_;
  // Figure-1 views: the first colouring's grains at the start and half way through the measurement.
  if (snapshot_strain_.empty() ||
      (snapshot_strain_.size() == 1 && strain_since_start >= settings_.snapshot_strain)) {
    snapshot_strain_.push_back(strain_since_start);
    snapshot_length_y_.push_back(cell.box().length_y);
    snapshot_x_.push_back(in_id_order(p, p.x));
    snapshot_y_.push_back(in_id_order(p, p.y));
  }
  if (record_ == settings_.records_per_colouring) {
    if (colouring_ + 1 >= settings_.colourings) return;  // every colouring done
    ++colouring_;
    colour(cell);
    colouring_start_strain_ = cell.strain();
  }
  const auto bins = static_cast<std::size_t>(settings_.bins);
  const auto stripes = static_cast<std::size_t>(settings_.stripes);
  const auto phases = static_cast<std::size_t>(settings_.phases);
  const double height = cell.box().length_y;
  std::vector<double> red_count(phases * bins, 0.0), total(bins, 0.0), stripe_count(stripes * bins, 0.0);
  std::vector<double> stripe_n(stripes, 0.0), stripe_z(stripes, 0.0), stripe_z2(stripes, 0.0),
      stripe_dy(stripes, 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    const auto b = std::min(bins - 1, static_cast<std::size_t>(p.y[k] / height * static_cast<double>(bins)));
    total[b] += 1.0;
    for (std::size_t phase = 0; phase < phases; ++phase)
      red_count[phase * bins + b] += (red_[id] >> phase) & 1u;
    if (stripe_[id] >= 0) {
      const auto s = static_cast<std::size_t>(stripe_[id]);
      const double dy = cell.unwrapped_y(k) - start_y_unwrapped_[id];
      const double z = start_offset_[id] + dy;  // height about the stripe's centre, unwrapped
      stripe_count[s * bins + b] += 1.0;
      stripe_n[s] += 1.0;
      stripe_z[s] += z;
      stripe_z2[s] += z * z;
      stripe_dy[s] += dy;
    }
  }
  const auto r = static_cast<std::size_t>(record_);
  const std::size_t at = record_index(colouring_, record_);
  std::vector<double> profile(bins);
  for (std::size_t phase = 0; phase < phases; ++phase) {
    for (std::size_t b = 0; b < bins; ++b)
      profile[b] = total[b] > 0 ? red_count[phase * bins + b] / total[b] : 0.5;
    if (record_ == 0) {
      // The colouring itself: a sharp step by construction (σ = 0), which a width fit can only approach.
      initial_variance_[phase] = common::profile_variance(profile);
      sigma2_[at * phases + phase] = 0.0;
    } else {
      const auto fit =
          common::fit_mixing_width(profile, height, red_phase_start(static_cast<int>(phase)) * height);
      if (!fit.converged) ++unconverged_fits_;
      sigma2_[at * phases + phase] = fit.sigma2;
    }
    mixing_index_[at * phases + phase] = common::variance_mixing_index(profile, initial_variance_[phase]);
    if (phase == 0)
      for (std::size_t b = 0; b < bins; ++b) profile_sum_[r * bins + b] += profile[b];
  }
  for (std::size_t s = 0; s < stripes; ++s) {
    if (stripe_n[s] <= 0) continue;
    const double mean = stripe_z[s] / stripe_n[s];
    stripe_variance_[at * stripes + s] = stripe_z2[s] / stripe_n[s] - mean * mean;
    stripe_drift_[at * stripes + s] = stripe_dy[s] / stripe_n[s];
    for (std::size_t b = 0; b < bins; ++b)
      stripe_profile_sum_[(r * stripes + s) * bins + b] += stripe_count[s * bins + b] / stripe_n[s];
  }
  if (colouring_ == 0) record_strain_[r] = cell.strain() - colouring_start_strain_;
  ++record_;
}

MixingAverages MixingObserver::averages() const {
  const int done = finished_colourings();
  if (done < 1) throw std::runtime_error("mixing: no colouring has finished");
  MixingAverages out;
  const auto records = static_cast<std::size_t>(settings_.records_per_colouring);
  const auto stripes = static_cast<std::size_t>(settings_.stripes),
             bins = static_cast<std::size_t>(settings_.bins);
  out.strain = record_strain_;
  const auto phases = static_cast<std::size_t>(settings_.phases);
  std::vector<double> values;
  // Mean and standard error over the colourings (and over `columns` of each, e.g. the phases).
  auto average = [&](const std::vector<double>& per_record, std::size_t width, std::size_t first_column,
                     std::size_t columns, std::size_t r, std::vector<double>& mean,
                     std::vector<double>& error) {
    values.clear();
    for (int c = 0; c < done; ++c)
      for (std::size_t k = first_column; k < first_column + columns; ++k)
        values.push_back(per_record[record_index(c, static_cast<int>(r)) * width + k]);
    const double m = finite_mean(values);
    mean.push_back(m);
    error.push_back(standard_error(values, m));
  };
  for (std::size_t r = 0; r < records; ++r) {
    average(sigma2_, phases, 0, phases, r, out.sigma2, out.sigma2_err);
    average(mixing_index_, phases, 0, phases, r, out.mixing_index, out.mixing_index_err);
    for (std::size_t s = 0; s < stripes; ++s) {
      average(stripe_variance_, stripes, s, 1, r, out.stripe_variance, out.stripe_variance_err);
      average(stripe_drift_, stripes, s, 1, r, out.stripe_drift, out.stripe_drift_err);
    }
    for (std::size_t b = 0; b < bins; ++b) out.profiles.push_back(profile_sum_[r * bins + b] / done);
    for (std::size_t s = 0; s < stripes; ++s)
      for (std::size_t b = 0; b < bins; ++b)
        out.stripe_profiles.push_back(stripe_profile_sum_[(r * stripes + s) * bins + b] / done);
  }
  return out;
}

std::vector<std::vector<double>> MixingObserver::colouring_sigma2() const {
  std::vector<std::vector<double>> out;
  const auto phases = static_cast<std::size_t>(settings_.phases);
  for (int c = 0; c < finished_colourings(); ++c)
    for (std::size_t k = 0; k < phases; ++k) {
      std::vector<double> row;
      for (int r = 0; r < settings_.records_per_colouring; ++r)
        row.push_back(sigma2_[record_index(c, r) * phases + k]);
      out.push_back(std::move(row));
    }
  return out;
}

void MixingObserver::save(common::Hdf5File& file, const std::string& group) const {
  if (red_.empty()) return;
  auto bytes = [](const auto& v) { return std::vector<std::int64_t>(v.begin(), v.end()); };
  file.write(group + "/red", bytes(red_));
  file.write(group + "/stripe", bytes(stripe_));
  file.write(group + "/first_red", bytes(first_red_));
  file.write(group + "/start_offset", start_offset_);
  file.write(group + "/start_y_unwrapped", start_y_unwrapped_);
  file.write(group + "/sigma2", sigma2_);
  file.write(group + "/mixing_index", mixing_index_);
  file.write(group + "/stripe_variance", stripe_variance_);
  file.write(group + "/stripe_drift", stripe_drift_);
  file.write(group + "/profile_sum", profile_sum_);
  file.write(group + "/stripe_profile_sum", stripe_profile_sum_);
  file.write(group + "/record_strain", record_strain_);
  file.write(group + "/initial_variance", initial_variance_);
  file.write(group + "/state",
             std::vector<double>{static_cast<double>(colouring_), static_cast<double>(record_),
                                 static_cast<double>(unconverged_fits_), colouring_start_strain_,
                                 measurement_start_strain_});
  file.write(group + "/snapshot_strain", snapshot_strain_);
  file.write(group + "/snapshot_length_y", snapshot_length_y_);
  for (std::size_t k = 0; k < snapshot_strain_.size(); ++k) {
    file.write(group + "/snapshot_x" + std::to_string(k), snapshot_x_[k]);
    file.write(group + "/snapshot_y" + std::to_string(k), snapshot_y_[k]);
  }
}

void MixingObserver::load(const common::Hdf5File& file, const std::string& group) {
  if (!file.exists(group + "/state")) return;
  const auto state = file.read_doubles(group + "/state");
  if (state.size() != 5)
    throw std::runtime_error("checkpoint " + file.path().string() + ": mixing state is damaged");
  auto damaged = [&](const std::string& what) {
    return std::runtime_error("checkpoint " + file.path().string() + ": mixing " + what);
  };
  const auto red = file.read_int64(group + "/red");
  const auto stripe = file.read_int64(group + "/stripe");
  const auto first_red = file.read_int64(group + "/first_red");
  const std::size_t n = red.size();
  if (stripe.size() != n || first_red.size() != n) throw damaged("colour arrays differ in length");
  red_.assign(red.begin(), red.end());
  first_red_.assign(first_red.begin(), first_red.end());
  stripe_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (stripe[k] < -1 || stripe[k] >= settings_.stripes) throw damaged("stripe out of range");
    stripe_[k] = static_cast<std::int8_t>(stripe[k]);
  }
  start_offset_ = file.read_doubles(group + "/start_offset");
  start_y_unwrapped_ = file.read_doubles(group + "/start_y_unwrapped");
  sigma2_ = file.read_doubles(group + "/sigma2");
  mixing_index_ = file.read_doubles(group + "/mixing_index");
  stripe_variance_ = file.read_doubles(group + "/stripe_variance");
  stripe_drift_ = file.read_doubles(group + "/stripe_drift");
  profile_sum_ = file.read_doubles(group + "/profile_sum");
  stripe_profile_sum_ = file.read_doubles(group + "/stripe_profile_sum");
  record_strain_ = file.read_doubles(group + "/record_strain");
  const auto records = static_cast<std::size_t>(settings_.colourings) *
                       static_cast<std::size_t>(settings_.records_per_colouring);
  const auto stripes = static_cast<std::size_t>(settings_.stripes),
             bins = static_cast<std::size_t>(settings_.bins);
  const auto per = static_cast<std::size_t>(settings_.records_per_colouring);
  const auto phases = static_cast<std::size_t>(settings_.phases);
  initial_variance_ = file.read_doubles(group + "/initial_variance");
  if (start_offset_.size() != n || start_y_unwrapped_.size() != n || sigma2_.size() != records * phases ||
      mixing_index_.size() != records * phases || initial_variance_.size() != phases ||
      stripe_variance_.size() != records * stripes || stripe_drift_.size() != records * stripes ||
      profile_sum_.size() != per * bins || stripe_profile_sum_.size() != per * stripes * bins ||
      record_strain_.size() != per)
    throw damaged("series were saved with other settings");
  colouring_ = static_cast<int>(state[0]);
  record_ = static_cast<int>(state[1]);
  if (colouring_ < 0 || colouring_ >= settings_.colourings || record_ < 0 ||
      record_ > settings_.records_per_colouring)
    throw damaged("position out of range");
  unconverged_fits_ = static_cast<std::int64_t>(state[2]);
  colouring_start_strain_ = state[3];
  measurement_start_strain_ = state[4];
  snapshot_strain_ = file.read_doubles(group + "/snapshot_strain");
  snapshot_length_y_ = file.read_doubles(group + "/snapshot_length_y");
  if (snapshot_length_y_.size() != snapshot_strain_.size()) throw damaged("snapshot heights are missing");
  snapshot_x_.clear();
  snapshot_y_.clear();
  for (std::size_t k = 0; k < snapshot_strain_.size(); ++k) {
    snapshot_x_.push_back(file.read_doubles(group + "/snapshot_x" + std::to_string(k)));
    snapshot_y_.push_back(file.read_doubles(group + "/snapshot_y" + std::to_string(k)));
    if (snapshot_x_.back().size() != n || snapshot_y_.back().size() != n)
      throw damaged("snapshot has the wrong size");
  }
}

void MixingObserver::write_results(common::Hdf5File& file) const {
  if (finished_colourings() < 1) return;
  const auto a = averages();
  const auto records = static_cast<std::size_t>(settings_.records_per_colouring);
  const auto stripes = static_cast<std::size_t>(settings_.stripes),
             bins = static_cast<std::size_t>(settings_.bins);
  // Red/blue, averaged over the colourings (the layout `granmix compare` reads), and per colouring.
  file.write("mixing/strain", a.strain);
  file.write("mixing/sigma2", a.sigma2);
  file.write("mixing/sigma2_err", a.sigma2_err);
  file.write("mixing/mixing_index", a.mixing_index);
  file.write("mixing/mixing_index_err", a.mixing_index_err);
  file.write_2d("mixing/profiles", a.profiles, records, bins);
  std::vector<double> per_colouring;
  for (const auto& row : colouring_sigma2())
    per_colouring.insert(per_colouring.end(), row.begin(), row.end());
  file.write_2d("mixing/colourings/sigma2", per_colouring,
                static_cast<std::size_t>(finished_colourings()) * static_cast<std::size_t>(settings_.phases),
                records);
  file.set_attribute("mixing", "colourings", static_cast<std::int64_t>(finished_colourings()));
  file.set_attribute("mixing", "phases", static_cast<std::int64_t>(settings_.phases));
  file.set_attribute("mixing", "unconverged_fits", unconverged_fits_);
  // The first colouring's red grains, at the start and half way (the end is the run's final state).
  file.write("mixing/red", std::vector<std::int64_t>(first_red_.begin(), first_red_.end()));
  for (std::size_t k = 0; k < snapshot_strain_.size(); ++k) {
    const std::string name = "mixing/snapshots/" + std::to_string(k);
    std::vector<double> xyz(3 * first_red_.size());
    for (std::size_t i = 0; i < first_red_.size(); ++i) {
      xyz[3 * i] = snapshot_x_[k][i];
      xyz[3 * i + 1] = snapshot_y_[k][i];
      xyz[3 * i + 2] = 0.0;
    }
    file.write_2d(name + "/position", xyz, first_red_.size(), 3);
    file.set_attribute(name, "strain", snapshot_strain_[k]);
    file.set_attribute(name, "length_y", snapshot_length_y_[k]);
  }
  file.set_attribute(
      "mixing", "units",
      std::string("averages over back-to-back colourings and their shifted phases at equal strain since "
                  "colouring; profiles: red fraction of phase 0 (red below L_y/2) per bin of y/L_y "
                  "(rows: strain); sigma2 in d^2; colourings/sigma2: one row per colouring and phase; "
                  "*_err: standard errors over them; red and snapshots: phase 0 of the colouring at the "
                  "start of measurement"));
  // Stripes.
  std::vector<double> centres;
  for (int s = 0; s < settings_.stripes; ++s) centres.push_back(stripe_centre(s));
  file.write("stripes/centre", centres);
  file.set_attribute("stripes", "width", settings_.stripe_width);
  file.write("stripes/strain", a.strain);
  file.write_2d("stripes/variance", a.stripe_variance, records, stripes);
  file.write_2d("stripes/variance_err", a.stripe_variance_err, records, stripes);
  file.write_2d("stripes/drift", a.stripe_drift, records, stripes);
  file.write_2d("stripes/drift_err", a.stripe_drift_err, records, stripes);
  file.write_2d("stripes/profiles", a.stripe_profiles, records * stripes, bins);
  file.set_attribute(
      "stripes", "units",
      std::string("centre and width in L_y; rows: strain since colouring (x stripe for profiles); "
                  "variance of the stripe grains' heights about the centre [d^2], unwrapped; drift: "
                  "mean displacement [d]; profiles: fraction of the stripe's grains per bin of y/L_y"));
}

}  // namespace granmix::dem
