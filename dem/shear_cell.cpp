#include "dem/shear_cell.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/core.h>
#include <omp.h>

#include "common/hdf5_file.hpp"
#include "dem/breakdown.hpp"
#include "dem/packing.hpp"

namespace granmix::dem {

namespace {
double combine_max(double a, double b) { return std::max(a, b); }
double combine_sum(double a, double b) { return a + b; }
// Imposed normal stress in the unit system (P = 1); named so no bare 1.0 stands for it.
constexpr double imposed_pressure = 1.0;
// Overlap beyond which the Hookean contact model is no longer meaningful (DESIGN.md §4) [d].
constexpr double max_physical_overlap = 0.1;
}  // namespace

ShearCell::ShearCell(const ShearCellParameters& params)
    : ShearCell(params, {}, {}) {}

ShearCell::ShearCell(const ShearCellParameters& params, Particles particles, LeesEdwardsBox box)
    : params_(params), derived_(derive(params)), law_(make_contact_law(params)), neighbor_list_(params.skin) {
  params_.validate();
  if (particles.size() == 0) {
    auto packing = random_loose_packing(params_);
    particles_ = std::move(packing.particles);
    box_ = packing.box;
  } else {
    particles_ = std::move(particles);
    box_ = box;
  }
  for (double r : particles_.radius) grain_area_ += std::numbers::pi * r * r;
  force_buffers_.resize(params_.threads, particles_.size());
  drift_x_.assign(particles_.size(), 0.0);
  drift_y_.assign(particles_.size(), 0.0);
  rebuild_list();
  compute_forces();
}

void ShearCell::start_shearing() {
  box_.shear_rate = derived_.shear_rate;
  for (std::size_t i = 0; i < particles_.size(); ++i) particles_.vx[i] += box_.streaming_velocity(particles_.y[i]);
}

bool ShearCell::list_needs_rebuild() const {
  // A pair's separation changes by at most the two grains' drifts relative to the affine flow plus the
  // affine change itself, γ̇t·r_y + (L_y/L_y0 − 1)·r_y, with |r_y| below the list range for any pair that
  // can come into contact. Rebuild before the sum can exceed the skin.
  const double affine = (strain_since_build_ + std::abs(box_.length_y / length_y_at_build_ - 1.0)) *
                        neighbor_list_.list_range();
  return 2.0 * std::sqrt(max_drift_sq_) + affine > neighbor_list_.skin();
}

void ShearCell::rebuild_list() {
  neighbor_list_.build(particles_, box_);
  std::fill(drift_x_.begin(), drift_x_.end(), 0.0);
  std::fill(drift_y_.begin(), drift_y_.end(), 0.0);
  max_drift_sq_ = 0.0;
  strain_since_build_ = 0.0;
  length_y_at_build_ = box_.length_y;
}

void ShearCell::compute_forces() {
  last_contacts_ = compute_contact_forces(law_, particles_, box_, neighbor_list_.pairs(), derived_.time_step,
                                          force_buffers_);
}

// Runs block(begin, end) → double over [0, n) on the cell's threads (one fixed block per thread) and
// combines the block results in block order, so a given thread count is bit-reproducible; with one
// thread it is a plain loop.
template <typename Block, typename Combine>
double ShearCell::for_grain_blocks(std::size_t n, const Block& block, const Combine& combine) const {
  const int threads = params_.threads;
  if (threads <= 1) return block(0, n);
  std::vector<double> results(static_cast<std::size_t>(threads), 0.0);
#pragma omp parallel num_threads(threads)
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const auto count = static_cast<std::size_t>(threads);
    results[t] = block(n * t / count, n * (t + 1) / count);
  }
  double combined = results.front();
  for (std::size_t t = 1; t < results.size(); ++t) combined = combine(combined, results[t]);
  return combined;
}

void ShearCell::step() {
  const double dt = derived_.time_step;
  const double half_dt = 0.5 * dt;
  auto& p = particles_;
  const std::size_t n = p.size();

  // Barostat (first order): the cell height follows the normal-stress error of the last step.
  double scale = 1.0;
  if (barostat_on_) {
    const double sigma_yy = (last_contacts_.virial_yy + kinetic_virial_yy_) / box_.area();
    scale = 1.0 + dt * (sigma_yy - imposed_pressure) / (imposed_pressure * params_.barostat_time);
  }
  const double shear_rate = box_.shear_rate;
  const double mid_height = 0.5 * box_.length_y;
  box_.advance_offset(dt);
  box_.length_y *= scale;

  const auto& box = box_;
  // First half kick and drift, grain by grain; with several threads each takes a fixed block of
  // grains, and the per-block maxima are combined in block order (deterministic).
  auto kick_and_drift = [&](std::size_t begin, std::size_t end) {
    double max_drift = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      p.vx[i] += half_dt * p.fx[i] * p.inv_mass[i];
      p.vy[i] += half_dt * p.fy[i] * p.inv_mass[i];
      p.omega[i] += half_dt * p.torque[i] * p.inv_inertia[i];
      const double dx = p.vx[i] * dt;
      const double dy = p.vy[i] * dt;
      // The mean flow at the step's mid-height (midpoint rule: exact for straight motion).
      const double nonaffine_dx = (p.vx[i] - shear_rate * (p.y[i] + 0.5 * dy - mid_height)) * dt;
      const double y_moved = p.y[i] + dy;
      const double remap_dy = (scale - 1.0) * y_moved;
      p.x[i] += dx;
      p.y[i] = y_moved + remap_dy;
      p.x_unwrapped[i] += dx;
      p.y_unwrapped[i] += dy + remap_dy;
      p.x_nonaffine[i] += nonaffine_dx;
      drift_x_[i] += nonaffine_dx;
      drift_y_[i] += dy;
      max_drift = std::max(max_drift, drift_x_[i] * drift_x_[i] + drift_y_[i] * drift_y_[i]);
      box.wrap(p.x[i], p.y[i], p.vx[i]);
    }
    return max_drift;
  };
  double max_drift_sq = std::max(max_drift_sq_, for_grain_blocks(n, kick_and_drift, combine_max));
  max_drift_sq_ = max_drift_sq;
  strain_since_build_ += std::abs(shear_rate) * dt;
  if (list_needs_rebuild()) rebuild_list();

  compute_forces();

  auto final_kick = [&](std::size_t begin, std::size_t end) {
    double virial = 0.0;
    for (std::size_t i = begin; i < end; ++i) {
      p.vx[i] += half_dt * p.fx[i] * p.inv_mass[i];
      p.vy[i] += half_dt * p.fy[i] * p.inv_mass[i];
      p.omega[i] += half_dt * p.torque[i] * p.inv_inertia[i];
      virial += p.vy[i] * p.vy[i] / p.inv_mass[i];
    }
    return virial;
  };
  const double kinetic_virial_yy = for_grain_blocks(n, final_kick, combine_sum);
  kinetic_virial_yy_ = kinetic_virial_yy;
  time_ += dt;
  ++steps_;
  if (shearing()) strain_ += shear_rate * dt;

  if (last_contacts_.max_overlap > max_physical_overlap || !std::isfinite(last_contacts_.virial_yy)) {
    const auto k = last_contacts_.max_overlap_pair;
    const auto i = neighbor_list_.pairs().first[k];
    throw PhysicalBreakdown(fmt::format(
        "overlap {:.4g} d (limit {}) between grains {} at ({:.4g}, {:.4g}) and {} at strain {:.4g}, time {:.6g} t_i",
        last_contacts_.max_overlap, max_physical_overlap, p.id[i], p.x[i], p.y[i],
        p.id[neighbor_list_.pairs().second[k]], strain_, time_));
  }
}

void ShearCell::check_sanity() const {
  const auto& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool finite = std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.vx[i]) &&
                        std::isfinite(p.vy[i]) && std::isfinite(p.omega[i]);
    const bool inside = p.x[i] >= 0.0 && p.x[i] < box_.length_x && p.y[i] >= 0.0 && p.y[i] < box_.length_y;
    if (!finite || !inside)
      throw PhysicalBreakdown(fmt::format("grain {} {} at ({:.6g}, {:.6g}) with velocity ({:.6g}, {:.6g}) at strain {:.4g}",
                                          p.id[i], finite ? "lost from the cell" : "has a non-finite state", p.x[i],
                                          p.y[i], p.vx[i], p.vy[i], strain_));
  }
  if (!std::isfinite(box_.length_y) || box_.length_y <= 0.0)
    throw PhysicalBreakdown(fmt::format("cell height became {} at strain {:.4g}", box_.length_y, strain_));
}

StressTensor ShearCell::stress() const { return measure().stress; }

CellMeasures ShearCell::measure() const {
  const auto& p = particles_;
  const std::size_t n = p.size();
  CellMeasures m;
  m.time = time_;
  m.strain = strain_;
  m.length_y = box_.length_y;
  const double area = box_.area();
  double kxx = 0.0, kxy = 0.0, kyy = 0.0, kinetic = 0.0, rotational = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double mass = 1.0 / p.inv_mass[i];
    const double ux = p.vx[i] - box_.streaming_velocity(p.y[i]);
    const double uy = p.vy[i];
    kxx += mass * ux * ux;
    kxy += mass * ux * uy;
    kyy += mass * uy * uy;
    kinetic += 0.5 * mass * (ux * ux + uy * uy);
    rotational += 0.5 * p.omega[i] * p.omega[i] / p.inv_inertia[i];
  }
  m.kinetic_stress = {kxx / area, kxy / area, kxy / area, kyy / area};
  m.stress = {(last_contacts_.virial_xx + kxx) / area, (last_contacts_.virial_xy + kxy) / area,
              (last_contacts_.virial_yx + kxy) / area, (last_contacts_.virial_yy + kyy) / area};
  m.packing_fraction = grain_area_ / area;
  m.kinetic_energy = kinetic / static_cast<double>(n);
  m.rotational_energy = rotational / static_cast<double>(n);
  m.max_overlap = last_contacts_.max_overlap;

  // Contacts and stored elastic energy from the current list (no history update).
  const auto& pairs = neighbor_list_.pairs();
  std::size_t contacts = 0;
  double elastic = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto i = pairs.first[k], j = pairs.second[k];
    const auto s = box_.min_image(p.x[j] - p.x[i], p.y[j] - p.y[i]);
    const double overlap = p.radius[i] + p.radius[j] - std::sqrt(s.dx * s.dx + s.dy * s.dy);
    if (overlap <= 0.0) continue;
    ++contacts;
    elastic += contact_elastic_energy(law_, overlap, pairs.tangential_stretch[k]);
  }
  m.coordination = 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
  m.elastic_energy = elastic / static_cast<double>(n);
  return m;
}

// The per-grain arrays of the dynamic state under their checkpoint names: one list for save and load.
template <typename Cell, typename F>
void ShearCell::for_each_grain_array(Cell& cell, F&& f) {
  auto& p = cell.particles_;
  f("x", p.x);
  f("y", p.y);
  f("vx", p.vx);
  f("vy", p.vy);
  f("omega", p.omega);
  f("radius", p.radius);
  f("fx", p.fx);
  f("fy", p.fy);
  f("torque", p.torque);
  f("x_unwrapped", p.x_unwrapped);
  f("y_unwrapped", p.y_unwrapped);
  f("x_nonaffine", p.x_nonaffine);
  f("drift_x", cell.drift_x_);
  f("drift_y", cell.drift_y_);
}

void ShearCell::save(common::Hdf5File& file, const std::string& group) const {
  const auto& p = particles_;
  auto put = [&](const char* name, const std::vector<double>& v) { file.write(group + "/" + name, v); };
  file.write(group + "/id", p.id);
  for_each_grain_array(*this, put);
  const auto& pairs = neighbor_list_.pairs();
  file.write(group + "/pairs/first", std::vector<std::int64_t>(pairs.first.begin(), pairs.first.end()));
  file.write(group + "/pairs/second", std::vector<std::int64_t>(pairs.second.begin(), pairs.second.end()));
  file.write(group + "/pairs/tangential_stretch", pairs.tangential_stretch);
  const std::vector<double> scalars{box_.length_x, box_.length_y, box_.shear_rate, box_.shear_offset, time_, strain_,
                                    kinetic_virial_yy_, last_contacts_.virial_xx, last_contacts_.virial_xy,
                                    last_contacts_.virial_yx, last_contacts_.virial_yy, last_contacts_.max_overlap,
                                    strain_since_build_, length_y_at_build_, max_drift_sq_,
                                    neighbor_list_.list_range(), barostat_on_ ? 1.0 : 0.0};
  put("scalars", scalars);
  const std::vector<std::int64_t> counters{steps_, neighbor_list_.builds(),
                                           static_cast<std::int64_t>(last_contacts_.contacts),
                                           static_cast<std::int64_t>(last_contacts_.max_overlap_pair)};
  file.write(group + "/counters", counters);
}

void ShearCell::load(const common::Hdf5File& file, const std::string& group) {
  auto get = [&](const char* name, std::vector<double>& v, std::size_t expected) {
    v = file.read_doubles(group + "/" + name);
    if (v.size() != expected)
      throw std::runtime_error("checkpoint " + file.path().string() + ": " + group + "/" + name + " has " +
                               std::to_string(v.size()) + " values, expected " + std::to_string(expected));
  };
  auto& p = particles_;
  const auto ids = file.read_int64(group + "/id");
  const std::size_t n = ids.size();
  if (n != static_cast<std::size_t>(derived_.grain_count))
    throw std::runtime_error("checkpoint " + file.path().string() + " holds " + std::to_string(n) +
                             " grains, the parameters give " + std::to_string(derived_.grain_count));
  p.resize(n);
  p.id = ids;
  for_each_grain_array(*this, [&](const char* name, std::vector<double>& v) { get(name, v, n); });
  for (std::size_t i = 0; i < n; ++i) {
    p.inv_mass[i] = 1.0 / disc_mass(p.radius[i]);
    p.inv_inertia[i] = 1.0 / disc_inertia(p.radius[i]);
  }
  grain_area_ = 0.0;
  for (double r : p.radius) grain_area_ += std::numbers::pi * r * r;
  PairList pairs;
  const auto first = file.read_int64(group + "/pairs/first");
  const auto second = file.read_int64(group + "/pairs/second");
  get("pairs/tangential_stretch", pairs.tangential_stretch, first.size());
  if (second.size() != first.size()) throw std::runtime_error("checkpoint " + file.path().string() + ": pair arrays differ in length");
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (first[k] < 0 || second[k] < 0 || static_cast<std::size_t>(first[k]) >= n || static_cast<std::size_t>(second[k]) >= n)
      throw std::runtime_error("checkpoint " + file.path().string() + ": pair " + std::to_string(k) + " names a missing grain");
    pairs.first.push_back(static_cast<std::uint32_t>(first[k]));
    pairs.second.push_back(static_cast<std::uint32_t>(second[k]));
  }
  std::vector<double> scalars;
  get("scalars", scalars, 17);
  std::vector<std::int64_t> counters = file.read_int64(group + "/counters");
  if (counters.size() != 4) throw std::runtime_error("checkpoint " + file.path().string() + ": bad counters");
  box_.length_x = scalars[0];
  box_.length_y = scalars[1];
  box_.shear_rate = scalars[2];
  box_.shear_offset = scalars[3];
  time_ = scalars[4];
  strain_ = scalars[5];
  kinetic_virial_yy_ = scalars[6];
  last_contacts_.virial_xx = scalars[7];
  last_contacts_.virial_xy = scalars[8];
  last_contacts_.virial_yx = scalars[9];
  last_contacts_.virial_yy = scalars[10];
  last_contacts_.max_overlap = scalars[11];
  strain_since_build_ = scalars[12];
  length_y_at_build_ = scalars[13];
  max_drift_sq_ = scalars[14];
  barostat_on_ = scalars[16] != 0.0;
  steps_ = counters[0];
  last_contacts_.contacts = static_cast<std::size_t>(counters[2]);
  last_contacts_.max_overlap_pair = static_cast<std::size_t>(counters[3]);
  // A damaged checkpoint (a flipped bit HDF5 cannot detect) must be refused here, not crash the
  // neighbour list: grain sizes within the parameters' range, the cell's width as derived, finite
  // scalars, the Lees–Edwards offset within one period.
  constexpr double checkpoint_relative_tolerance = 1e-12;
  auto refuse = [&](const std::string& what) {
    throw std::runtime_error("checkpoint " + file.path().string() + " is damaged: " + what);
  };
  for (double v : scalars)
    if (!std::isfinite(v)) refuse("a non-finite cell scalar");
  const double tolerance = checkpoint_relative_tolerance * params_.diameter_max;
  for (std::size_t i = 0; i < n; ++i)
    if (!(p.radius[i] >= 0.5 * params_.diameter_min - tolerance && p.radius[i] <= 0.5 * params_.diameter_max + tolerance))
      refuse("grain " + std::to_string(p.id[i]) + " has radius " + std::to_string(p.radius[i]));
  if (std::abs(box_.length_x - derived_.length_x) > checkpoint_relative_tolerance * derived_.length_x)
    refuse("cell width " + std::to_string(box_.length_x) + ", the parameters give " + std::to_string(derived_.length_x));
  if (!(std::abs(box_.shear_offset) <= box_.length_x) || !(box_.length_y > 0.0)) refuse("cell offset or height");
  neighbor_list_.restore(std::move(pairs), scalars[15], counters[1]);
  force_buffers_.resize(params_.threads, n);
  check_sanity();
}

}  // namespace granmix::dem
