#pragma once
// Shear-induced diffusion measured while the cell runs (paper eqs 3–7, DESIGN.md §1 "Measured"):
// MSD of unwrapped y (and of x relative to the mean flow) and the velocity autocorrelations, all
// grains × all time origins, in multiple-tau correlators; δv, Ψ, D_einstein, D_green_kubo with errors
// from error blocks in time.
#include <cstdint>
#include <memory>
#include <vector>

#include "dem/correlator.hpp"
#include "dem/observer.hpp"
#include "dem/parameters.hpp"

namespace granmix::dem {

struct DiffusionSettings {
  std::int64_t sample_every_steps = 1;  // sampling interval Δ in steps
  int points_per_level = 16;            // multiple-tau p
  int levels = 8;                       // multiple-tau L
  int error_blocks = 10;                // blocks in time for statistical errors
  std::int64_t expected_samples = 1;    // samples over the measurement, to assign blocks
  // From this many grains a sample is shared among the cell's threads (tests set 0 to share any cell).
  std::size_t min_grains_to_share = min_grains_to_share_samples;
};

// Sampling chosen from the paper's estimate of Ψ (eq 8, closure/paper_law.hpp): Δ ≈ Ψ/50 so the VACF is
// resolved, lags up to max(5 strains, 40 Ψ) (but at most half the measured strain) for the MSD slope.
DiffusionSettings default_diffusion_settings(const ShearCellParameters& params);

// Results for one direction.
struct DirectionalDiffusion {
  std::vector<double> lag_time;                 // [t_i]
  std::vector<double> msd;                      // ⟨Δ²⟩ [d²]
  std::vector<double> vacf;                     // normalised velocity autocorrelation C(τ), C(0) = 1
  double delta_v = 0, delta_v_err = 0;          // δv [d/t_i]
  double psi = 0, psi_err = 0, psi_cutoff = 0;  // Ψ and where its integral stopped [t_i]
  bool psi_reached_zero = false;
  double D_einstein = 0, D_einstein_err = 0;      // [d²/t_i]
  double D_green_kubo = 0, D_green_kubo_err = 0;  // δv²Ψ [d²/t_i]
};

struct DiffusionSummary {
  DirectionalDiffusion y;  // transverse to the flow (the paper's quantities)
  DirectionalDiffusion x;  // along the flow, relative to the mean streaming displacement
  double fit_window_start = 0, fit_window_end = 0;  // Einstein fit window [t_i]
  bool fit_window_short = false;  // the run was too short for a window of at least a factor 2
  double shear_rate = 0;
};

class DiffusionObserver final : public Observer {
 public:
  DiffusionObserver(const ShearCellParameters& params, DiffusionSettings settings);
  std::string name() const override { return "diffusion"; }
  std::int64_t sample_every_steps() const override { return settings_.sample_every_steps; }
  void start(const ShearCell& cell) override;
  void sample(const ShearCell& cell) override;
  void save(common::Hdf5File& file, const std::string& group) const override;
  void load(const common::Hdf5File& file, const std::string& group) override;
  void write_results(common::Hdf5File& file) const override;

  // Throws std::runtime_error before any sample was taken.
  DiffusionSummary summary() const;
  const DiffusionSettings& settings() const { return settings_; }

 private:
  void ensure_correlators(std::size_t grains);
  double sample_interval_time() const;

  ShearCellParameters params_;
  DiffusionSettings settings_;
  std::unique_ptr<MultipleTauCorrelator> msd_y_, msd_x_, vacf_y_, vacf_x_;
  // Per error block: Σ v, Σ v², count, for both directions ([block][4] = vy, vy², ux, ux²).
  std::vector<double> velocity_sums_;
  std::vector<double> velocity_counts_;
  std::int64_t samples_ = 0;
  std::vector<double> scratch_;
};

}  // namespace granmix::dem
