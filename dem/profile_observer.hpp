#pragma once
// Profiles across the height of the cell, with errors (issue 10, DESIGN.md §7): in bins of y/L_y, the
// packing fraction φ(y) (exact disc–slab areas), the mean velocity v_x(y), the local shear rate and
// inertial number I(y) = γ̇(y) d √(ρ/σ_yy(y)), the stress σ(y) (contact part distributed along each
// contact's branch vector, Irving–Kirkwood; kinetic part from velocities relative to the bin's mean
// flow), the body-force density b(y), and the momentum balance of the heterogeneous cell,
// dτ/dy = −b with τ = −σ_yx the x-momentum flux through horizontal planes. Streamed: sums per bin and
// per error block, constant memory.
#include <cstdint>
#include <vector>

#include "dem/observer.hpp"
#include "dem/parameters.hpp"

namespace granmix::dem {

struct ProfileSettings {
  int bins = 10;
  std::int64_t sample_every_steps = 1;
  int error_blocks = 10;
  std::int64_t expected_samples = 1;  // over the measurement, to assign samples to error blocks
  // From this many grains a sample is shared among the cell's threads (tests set 0 to share any cell).
  std::size_t min_grains_to_share = min_grains_to_share_samples;
};

// bins = max(8, grains_y/4) (about four grain layers per bin: the modulation's wavelength L_y is then
// resolved by ≥ 8 bins, and each bin holds enough contacts for its stress); one sample every 0.01 strain.
ProfileSettings default_profile_settings(const ShearCellParameters& params);

// A profile: per bin, mean and standard error (from the error blocks).
struct Profile {
  std::vector<double> mean, error;
};

struct ProfileSummary {
  std::vector<double> y_over_height;  // bin centres y/L_y
  Profile packing_fraction;           // φ
  Profile velocity_x;                 // v_x [d/t_i], lab frame (the cell's mean flow is γ̇(y − L_y/2))
  Profile shear_rate;                 // dv_x/dy [1/t_i], centred differences (Lees–Edwards periodic)
  Profile inertial_number;            // I(y) = γ̇(y) d √(ρ/σ_yy(y)), d = 1
  Profile sigma_xx, sigma_xy, sigma_yx, sigma_yy;  // contact + kinetic, positive in compression [P]
  Profile kinetic_xy, kinetic_yy;                  // their kinetic parts [P]
  Profile shear_stress;                            // τ = −σ_yx [P], x-momentum flux through y-planes
  Profile friction;                                // τ/σ_yy
  Profile body_force_density;                      // b(y) [P/d]: body force per area
  // Momentum balance: τ(y) − ⟨τ⟩ against −∫b dy (from the same bins, Fourier-integrated; bin averaging
  // acts on both alike), per bin with the error of the difference.
  Profile shear_stress_from_body_force;
  Profile momentum_residual;
  double momentum_chi2_per_bin = 0.0;  // Σ (residual/error)² / bins
  double max_abs_residual_over_error = 0.0;
  // First Fourier mode of τ(y)/P: τ/P ≈ μ0 + A cos(2πy/L_y) (+ a sine part that should vanish).
  double friction_mean = 0.0, friction_mean_err = 0.0;
  double modulation_measured = 0.0, modulation_measured_err = 0.0;
  double inertial_min = 0.0, inertial_max = 0.0;  // over the bins, of the means
  bool plug = false;  // some bin's mean shear rate is below the quasi-static bound (or reversed)
  std::int64_t samples = 0;
};

class ProfileObserver final : public Observer {
 public:
  ProfileObserver(const ShearCellParameters& params, ProfileSettings settings);
  std::string name() const override { return "profiles"; }
  std::int64_t sample_every_steps() const override { return settings_.sample_every_steps; }
  void start(const ShearCell& cell) override;
  void sample(const ShearCell& cell) override;
  void save(common::Hdf5File& file, const std::string& group) const override;
  void load(const common::Hdf5File& file, const std::string& group) override;
  void write_results(common::Hdf5File& file) const override;

  // Throws std::runtime_error before any sample was taken.
  ProfileSummary summary() const;
  const ProfileSettings& settings() const { return settings_; }

 private:
  // Per-sample densities summed per [block][bin][quantity]; see profile_observer.cpp for the list.
  double& sum(int block, int bin, int quantity) {
    return sums_[(static_cast<std::size_t>(block) * static_cast<std::size_t>(settings_.bins) +
                  static_cast<std::size_t>(bin)) *
                     quantities +
                 static_cast<std::size_t>(quantity)];
  }
  double sum(int block, int bin, int quantity) const {
    return sums_[(static_cast<std::size_t>(block) * static_cast<std::size_t>(settings_.bins) +
                  static_cast<std::size_t>(bin)) *
                     quantities +
                 static_cast<std::size_t>(quantity)];
  }
  static constexpr std::size_t quantities = 15;

  ShearCellParameters params_;
  ProfileSettings settings_;
  std::vector<double> sums_;
  std::vector<double> sample_sums_;  // one sample's, per thread (sample)
  std::vector<double> block_samples_;
  std::int64_t samples_ = 0;
  double mean_velocity_jump_ = 0.0;  // Σ over samples of γ̇ L_y [d/t_i], for the periodic gradient
  double mean_height_ = 0.0;         // Σ over samples of L_y [d]
};

}  // namespace granmix::dem
