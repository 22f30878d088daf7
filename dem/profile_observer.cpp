#include "dem/profile_observer.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "common/hdf5_file.hpp"
#include "dem/body_force.hpp"
#include "dem/counting_sort.hpp"
#include "dem/diffusion_analysis.hpp"
#include "dem/exact_sum.hpp"
#include "dem/shear_cell.hpp"

namespace granmix::dem {

namespace {

constexpr double profile_interval_strain = 0.01;
constexpr int min_bins = 8;
constexpr int layers_per_bin = 4;

// Quantities summed per bin, each a density (divided by the bin's area L_x h at that sample).
enum Quantity : int {
  q_area = 0,        // Σ disc q_area inside the bin → φ
  q_mass,            // Σ m → ρφ
  q_momentum_x,      // Σ m u_x, u_x = v_x − γ̇(y − L_y/2)
  q_momentum_y,      // Σ m v_y
  q_kinetic_xx,      // Σ m u_x²
  q_kinetic_xy,      // Σ m u_x v_y
  q_kinetic_yy,      // Σ m v_y²
  q_contact_xx,      // Σ r_x f_x, along each branch vector (Irving–Kirkwood)
  q_contact_xy,      // Σ r_x f_y
  q_contact_yx,      // Σ r_y f_x
  q_contact_yy,      // Σ r_y f_y
  q_body_force,      // Σ f_x of the body force
  q_streaming_mass,  // Σ m γ̇(y − L_y/2): the linear streaming part of Σ m v_x
  q_grain_count,     // Σ 1
  q_quantity_count
};
static_assert(q_quantity_count <= 15);

// Area of a disc of radius r below the line at height z above its centre [d²].
double disc_area_below(double z, double r) {
  if (z <= -r) return 0.0;
  if (z >= r) return std::numbers::pi * r * r;
  return r * r * (0.5 * std::numbers::pi + std::asin(z / r)) + z * std::sqrt(r * r - z * z);
}

// Calls f(bin, fraction) for the bins a y-interval [y0, y1] (any order, any periodic image) overlaps,
// with the fraction of its length in each; a degenerate interval goes whole to the bin of y0.
template <typename F>
void for_each_bin_of_interval(double y0, double y1, double bin_height, int bins, F&& f) {
  const double lo = std::min(y0, y1), hi = std::max(y0, y1);
  auto wrap = [bins](long b) { return static_cast<int>(((b % bins) + bins) % bins); };
  const long first = static_cast<long>(std::floor(lo / bin_height));
  if (hi - lo < 1e-12 * bin_height) {
    f(wrap(first), 1.0);
    return;
  }
  const long last = static_cast<long>(std::floor(hi / bin_height));
  for (long b = first; b <= last; ++b) {
    const double overlap = std::min(hi, (b + 1) * bin_height) - std::max(lo, b * bin_height);
    if (overlap > 0.0) f(wrap(b), overlap / (hi - lo));
  }
}

Profile to_profile(const std::vector<std::vector<double>>& per_block) {
  // per_block[block][bin] → mean ± standard error over the blocks.
  Profile out;
  const std::size_t bins = per_block.empty() ? 0 : per_block.front().size();
  out.mean.resize(bins);
  out.error.resize(bins);
  std::vector<double> values(per_block.size());
  for (std::size_t k = 0; k < bins; ++k) {
    for (std::size_t b = 0; b < per_block.size(); ++b) values[b] = per_block[b][k];
    const auto e = block_estimate(values);
    out.mean[k] = e.mean;
    out.error[k] = e.error;
  }
  return out;
}

}  // namespace

ProfileSettings default_profile_settings(const ShearCellParameters& params) {
  ProfileSettings s;
  s.bins = std::max(min_bins, params.grains_y / layers_per_bin);
  const auto derived = derive(params);
  s.sample_every_steps =
      std::max<std::int64_t>(1, std::llround(profile_interval_strain / derived.strain_per_step));
  s.expected_samples =
      std::max<std::int64_t>(1, std::llround(params.measure_strain / derived.strain_per_step /
                                             static_cast<double>(s.sample_every_steps)));
  return s;
}

ProfileObserver::ProfileObserver(const ShearCellParameters& params, ProfileSettings settings)
    : params_(params), settings_(settings) {
  if (settings_.bins < 4) throw std::invalid_argument("profiles: bins must be >= 4");
  if (settings_.error_blocks < 2) throw std::invalid_argument("profiles: error_blocks must be >= 2");
  sums_.assign(static_cast<std::size_t>(settings_.error_blocks) * static_cast<std::size_t>(settings_.bins) *
                   quantities,
               0.0);
  block_samples_.assign(static_cast<std::size_t>(settings_.error_blocks), 0.0);
}

void ProfileObserver::start(const ShearCell& cell) {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  std::fill(block_samples_.begin(), block_samples_.end(), 0.0);
  samples_ = 0;
  mean_velocity_jump_ = mean_height_ = 0.0;
  sample(cell);
}

void ProfileObserver::sample(const ShearCell& cell) {
  const int block = static_cast<int>(std::min<std::int64_t>(
      settings_.error_blocks - 1, samples_ * settings_.error_blocks / settings_.expected_samples));
  ++samples_;
  block_samples_[static_cast<std::size_t>(block)] += 1.0;
  const auto& p = cell.particles();
  const auto& box = cell.box();
  const int bins = settings_.bins;
  const double height = box.length_y;
  const double bin_height = height / bins;
  const double inverse_bin_area = 1.0 / (box.length_x * bin_height);
  mean_velocity_jump_ += box.velocity_jump();
  mean_height_ += height;

  // The sample's sums per [bin][quantity], on the cell's threads: each thread a share of the grains and
  // of the contact groups, every term split for an exact sum (split_for_exact_sum: to ~4e-19 of the
  // densities, of order 1), so the sums do not depend on how the grains and contacts were split. On one
  // thread while the other waited, this sample was 0.4% of a two-thread 10⁴-grain run (perf,
  // docs/dem-validation.md, 2026-12-25).
  const std::size_t n = p.size();
  const int threads = n >= settings_.min_grains_to_share ? cell.parameters().threads : 1;
  const std::size_t slice = static_cast<std::size_t>(bins) * quantities;
  sample_sums_.assign(2 * static_cast<std::size_t>(threads) * slice, 0.0);  // [thread][high, low][slice]
  on_threads(threads, [&](int t) {
    double* high = sample_sums_.data() + 2 * static_cast<std::size_t>(t) * slice;
    double* low = high + slice;
    auto add = [&](int bin, int q, double value) {
      const auto part = split_for_exact_sum(value * inverse_bin_area);
      const std::size_t at = static_cast<std::size_t>(bin) * quantities + static_cast<std::size_t>(q);
      high[at] += part.high;
      low[at] += part.low;
    };
    const std::size_t first_slot = chunk_begin(n, threads, t), end_slot = chunk_begin(n, threads, t + 1);
    for (std::size_t i = first_slot; i < end_slot; ++i) {
      const double mass = 1.0 / inverse_mass(p.radius[i]);
      const double y = p.y[i], r = p.radius[i];
      const int bin = std::min(bins - 1, static_cast<int>(y / bin_height));
      const double streaming = box.streaming_velocity(y);
      const double ux = p.vx[i] - streaming, vy = p.vy[i];
      add(bin, q_mass, mass);
      add(bin, q_momentum_x, mass * ux);
      add(bin, q_momentum_y, mass * vy);
      add(bin, q_kinetic_xx, mass * ux * ux);
      add(bin, q_kinetic_xy, mass * ux * vy);
      add(bin, q_kinetic_yy, mass * vy * vy);
      add(bin, q_streaming_mass, mass * streaming);
      add(bin, q_grain_count, 1.0);
      add(bin, q_body_force, cell.body_force_x(i));
      // Disc area per bin, exactly: the bins the disc spans (through the periodic boundary too).
      const long first = static_cast<long>(std::floor((y - r) / bin_height));
      const long last = static_cast<long>(std::floor((y + r) / bin_height));
      for (long b = first; b <= last; ++b) {
        const double inside =
            disc_area_below((b + 1) * bin_height - y, r) - disc_area_below(b * bin_height - y, r);
        add(static_cast<int>(((b % bins) + bins) % bins), q_area, inside);
      }
    }
    // Contact stress along the branch vectors (the force on the second grain, r from first to second).
    for (int group = t; group < cell.contact_groups(); group += threads)
      cell.for_each_contact_in_group(group, [&](std::uint32_t i, std::uint32_t j, double fx, double fy) {
        const auto s = box.min_image(p.x[j] - p.x[i], p.y[j] - p.y[i]);
        for_each_bin_of_interval(p.y[i], p.y[i] + s.dy, bin_height, bins, [&](int bin, double fraction) {
          add(bin, q_contact_xx, fraction * s.dx * fx);
          add(bin, q_contact_xy, fraction * s.dx * fy);
          add(bin, q_contact_yx, fraction * s.dy * fx);
          add(bin, q_contact_yy, fraction * s.dy * fy);
        });
      });
  });
  double* block_sums = &sum(block, 0, 0);
  for (std::size_t at = 0; at < slice; ++at) {
    double high = 0.0, low = 0.0;  // exact: every part is on its grid
    for (int t = 0; t < threads; ++t) {
      high += sample_sums_[2 * static_cast<std::size_t>(t) * slice + at];
      low += sample_sums_[(2 * static_cast<std::size_t>(t) + 1) * slice + at];
    }
    block_sums[at] += high + low;
  }
}

ProfileSummary ProfileObserver::summary() const {
  if (samples_ < 1) throw std::runtime_error("profiles: no samples were taken");
  ProfileSummary out;
  out.samples = samples_;
  const int bins = settings_.bins;
  const auto nb = static_cast<std::size_t>(bins);
  const double height = mean_height_ / static_cast<double>(samples_);
  const double jump = mean_velocity_jump_ / static_cast<double>(samples_);
  const double bin_height = height / bins;
  const double wavenumber = 2.0 * std::numbers::pi / height;
  for (int k = 0; k < bins; ++k) out.y_over_height.push_back((k + 0.5) / bins);

  // Per block: every profile, then the block estimates.
  std::vector<int> used;
  for (int b = 0; b < settings_.error_blocks; ++b)
    if (block_samples_[static_cast<std::size_t>(b)] > 0) used.push_back(b);
  const std::size_t blocks = used.size();
  auto per_block = [&](auto&& value) {
    std::vector<std::vector<double>> out_blocks(blocks, std::vector<double>(nb));
    for (std::size_t u = 0; u < blocks; ++u) {
      const int b = used[u];
      const double n = block_samples_[static_cast<std::size_t>(b)];
      auto mean_of = [&](int k, int q) { return sum(b, k, q) / n; };
      for (int k = 0; k < bins; ++k) out_blocks[u][static_cast<std::size_t>(k)] = value(mean_of, k);
    }
    return out_blocks;
  };
  auto kinetic = [](auto& m, int k, int q, int a, int c) {
    return m(k, q) - m(k, a) * m(k, c) / m(k, q_mass);  // Σ m u u − (Σ m u)(Σ m u)/Σ m, per area
  };
  const auto phi = per_block([](auto& m, int k) { return m(k, q_area); });
  const auto velocity =
      per_block([](auto& m, int k) { return (m(k, q_momentum_x) + m(k, q_streaming_mass)) / m(k, q_mass); });
  auto stress_blocks = [&](int contact, int kinetic_q, int a, int c) {
    return per_block([&](auto& m, int k) { return m(k, contact) + kinetic(m, k, kinetic_q, a, c); });
  };
  const auto sxx = stress_blocks(q_contact_xx, q_kinetic_xx, q_momentum_x, q_momentum_x);
  const auto sxy = stress_blocks(q_contact_xy, q_kinetic_xy, q_momentum_x, q_momentum_y);
  const auto syx = stress_blocks(q_contact_yx, q_kinetic_xy, q_momentum_x, q_momentum_y);
  const auto syy = stress_blocks(q_contact_yy, q_kinetic_yy, q_momentum_y, q_momentum_y);
  const auto kxy =
      per_block([&](auto& m, int k) { return kinetic(m, k, q_kinetic_xy, q_momentum_x, q_momentum_y); });
  const auto kyy =
      per_block([&](auto& m, int k) { return kinetic(m, k, q_kinetic_yy, q_momentum_y, q_momentum_y); });
  const auto body = per_block([](auto& m, int k) { return m(k, q_body_force); });

  // Derived per block: shear rate (centred differences, v_x periodic up to the jump γ̇L_y), I, τ, μ,
  // and the momentum balance.
  std::vector<std::vector<double>> rate(blocks, std::vector<double>(nb)),
      inertial = rate, tau = rate, friction = rate, tau_from_body = rate, residual = rate;
  std::vector<double> friction_mean(blocks), modulation_cos(blocks);
  // Bin averaging multiplies a Fourier mode by sinc(κh/2); the first mode's amplitude is divided by it.
  const double first_mode_sinc = std::sin(0.5 * wavenumber * bin_height) / (0.5 * wavenumber * bin_height);
  for (std::size_t u = 0; u < blocks; ++u) {
    for (int k = 0; k < bins; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const double above = k + 1 < bins ? velocity[u][kk + 1] : velocity[u][0] + jump;
      const double below = k > 0 ? velocity[u][kk - 1] : velocity[u][nb - 1] - jump;
      rate[u][kk] = (above - below) / (2.0 * bin_height);
      inertial[u][kk] = rate[u][kk] / std::sqrt(std::max(syy[u][kk], 1e-300));  // d = ρ = 1
      tau[u][kk] = -syx[u][kk];
      friction[u][kk] = tau[u][kk] / syy[u][kk];
    }
    // dτ/dy = −b, mode by mode: τ̂_m = −b̂_m / (iκ_m) for 0 < m < bins/2 (the Nyquist mode has no sine).
    double tau_mean = 0.0;
    for (double v : tau[u]) tau_mean += v;
    tau_mean /= bins;
    for (int k = 0; k < bins; ++k) tau_from_body[u][static_cast<std::size_t>(k)] = 0.0;
    for (int m = 1; 2 * m < bins; ++m) {
      std::complex<double> b_hat = 0.0;
      for (int k = 0; k < bins; ++k)
        b_hat +=
            body[u][static_cast<std::size_t>(k)] * std::polar(1.0, -2.0 * std::numbers::pi * m * k / bins);
      b_hat /= static_cast<double>(bins);
      const std::complex<double> tau_hat = -b_hat / (std::complex<double>(0.0, 1.0) * (m * wavenumber));
      for (int k = 0; k < bins; ++k)
        tau_from_body[u][static_cast<std::size_t>(k)] +=
            2.0 * std::real(tau_hat * std::polar(1.0, 2.0 * std::numbers::pi * m * k / bins));
    }
    double mean_friction = 0.0, cos_sum = 0.0;
    for (int k = 0; k < bins; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      residual[u][kk] = (tau[u][kk] - tau_mean) - tau_from_body[u][kk];
      mean_friction += tau[u][kk];  // τ/P with P = 1
      cos_sum += tau[u][kk] * std::cos(wavenumber * (k + 0.5) * bin_height);
    }
    friction_mean[u] = mean_friction / bins;
    modulation_cos[u] = 2.0 * cos_sum / bins / first_mode_sinc;
  }
  out.packing_fraction = to_profile(phi);
  out.velocity_x = to_profile(velocity);
  out.shear_rate = to_profile(rate);
  out.inertial_number = to_profile(inertial);
  out.sigma_xx = to_profile(sxx);
  out.sigma_xy = to_profile(sxy);
  out.sigma_yx = to_profile(syx);
  out.sigma_yy = to_profile(syy);
  out.kinetic_xy = to_profile(kxy);
  out.kinetic_yy = to_profile(kyy);
  out.shear_stress = to_profile(tau);
  out.friction = to_profile(friction);
  out.body_force_density = to_profile(body);
  out.shear_stress_from_body_force = to_profile(tau_from_body);
  out.momentum_residual = to_profile(residual);
  const auto mu = block_estimate(friction_mean), amplitude = block_estimate(modulation_cos);
  out.friction_mean = mu.mean;
  out.friction_mean_err = mu.error;
  out.modulation_measured = amplitude.mean;
  out.modulation_measured_err = amplitude.error;
  double chi2 = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < nb; ++k) {
    const double e = out.momentum_residual.error[k];
    const double z = e > 0.0 ? out.momentum_residual.mean[k] / e : 0.0;
    chi2 += z * z;
    worst = std::max(worst, std::abs(z));
  }
  out.momentum_chi2_per_bin = chi2 / bins;
  out.max_abs_residual_over_error = worst;
  out.inertial_min = *std::min_element(out.inertial_number.mean.begin(), out.inertial_number.mean.end());
  out.inertial_max = *std::max_element(out.inertial_number.mean.begin(), out.inertial_number.mean.end());
  out.plug = out.inertial_min < quasi_static_inertial_number;
  return out;
}

void ProfileObserver::save(common::Hdf5File& file, const std::string& group) const {
  if (samples_ == 0) return;
  file.write(group + "/sums", sums_);
  file.write(group + "/block_samples", block_samples_);
  file.write(group + "/state",
             std::vector<double>{static_cast<double>(samples_), mean_velocity_jump_, mean_height_});
}

void ProfileObserver::load(const common::Hdf5File& file, const std::string& group) {
  if (!file.exists(group + "/state")) return;
  auto sums = file.read_doubles(group + "/sums");
  auto blocks = file.read_doubles(group + "/block_samples");
  const auto state = file.read_doubles(group + "/state");
  if (sums.size() != sums_.size() || blocks.size() != block_samples_.size() || state.size() != 3)
    throw std::runtime_error("checkpoint " + file.path().string() + ": " + group +
                             " was saved with other settings");
  sums_ = std::move(sums);
  block_samples_ = std::move(blocks);
  samples_ = static_cast<std::int64_t>(state[0]);
  mean_velocity_jump_ = state[1];
  mean_height_ = state[2];
}

void ProfileObserver::write_results(common::Hdf5File& file) const {
  if (samples_ == 0) return;
  const auto s = summary();
  file.write("profiles/y_over_height", s.y_over_height);
  auto put = [&](const std::string& name, const Profile& profile) {
    file.write("profiles/" + name, profile.mean);
    file.write("profiles/" + name + "_err", profile.error);
  };
  put("packing_fraction", s.packing_fraction);
  put("velocity_x", s.velocity_x);
  put("shear_rate", s.shear_rate);
  put("inertial_number", s.inertial_number);
  put("sigma_xx", s.sigma_xx);
  put("sigma_xy", s.sigma_xy);
  put("sigma_yx", s.sigma_yx);
  put("sigma_yy", s.sigma_yy);
  put("kinetic_xy", s.kinetic_xy);
  put("kinetic_yy", s.kinetic_yy);
  put("shear_stress", s.shear_stress);
  put("friction", s.friction);
  put("body_force_density", s.body_force_density);
  put("shear_stress_from_body_force", s.shear_stress_from_body_force);
  put("momentum_residual", s.momentum_residual);
  file.set_attribute(
      "profiles", "units",
      std::string("y_over_height: bin centres y/L_y; velocity_x in d/t_i (lab frame); shear_rate in "
                  "1/t_i; sigma_*, shear_stress (tau = -sigma_yx) in P, positive in compression; "
                  "body_force_density in P/d; *_err: standard errors over time blocks"));
}

}  // namespace granmix::dem
