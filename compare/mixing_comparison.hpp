#pragma once
// Continuum against DEM in the Figure-1 mixing cell (issue "Continuum prediction against direct DEM"):
// reads a `granmix shear` run (run.h5 mixing profiles and MSD, summary.json inputs) and a
// `granmix mix` run (fields.h5 mixing records), and compares their mixing-zone growth on one footing:
// σ²(t) from the same periodic-erf fit, D_mix = ½ dσ²/dt after the ballistic start.
#include <filesystem>
#include <string>
#include <vector>

#include "closure/diffusivity_law.hpp"

namespace granmix::compare {

// The mixing record of either side, in DEM units (d, t_i).
struct MixingRecord {
  std::vector<double> strain;        // since the colouring
  std::vector<double> sigma2;        // [d²]
  std::vector<double> mixing_index;  // M
  std::vector<std::vector<double>> profiles;  // red fraction over equal bins of y/L_y, per strain
  double shear_rate = 0.0;           // γ̇ [1/t_i]
  double height = 0.0;               // L_y [d]
  // DEM runs average σ² over back-to-back colourings; each colouring's own σ²(t) at the same strains
  // (empty for a continuum run, or a run of one colouring).
  std::vector<std::vector<double>> colouring_sigma2;
};

struct DemMixing {
  MixingRecord record;
  double inertial_number = 0.0, cohesion_number = 0.0;
  int grains_x = 0, grains_y = 0;
  std::vector<double> msd_lag, msd;  // [t_i], [d²]
  // The run's Einstein diffusivity from the MSD of all grains [γ̇d²] (0 if the summary has none):
  // a far less noisy measure of the same D than one red/blue interface's σ²(t).
  double D_einstein = 0.0, D_einstein_err = 0.0;
};

struct ContinuumMixing {
  MixingRecord record;
  double diffusivity = 0.0;  // D the law gave [d²/t_i]
  std::string law;
};

// Throw std::invalid_argument naming the directory and what is missing or malformed.
DemMixing load_dem_mixing(const std::filesystem::path& dem_run);
ContinuumMixing load_continuum_mixing(const std::filesystem::path& continuum_run);

// Averages a profile over `cells` equal cells of [0, 1) onto `bins` equal bins (exact overlaps).
std::vector<double> rebin_profile(const std::vector<double>& cells, std::size_t bins);

struct MixingComparison {
  double fickian_from_strain = 0.0;  // where the DEM MSD's local exponent stays below 1.1
  double window_start_strain = 0.0, window_end_strain = 0.0;  // fit window of D_mix
  // [γ̇d²]: the mean over the DEM's colourings of each one's fitted D (error: their standard error), or
  // the fit of the one colouring (error: from its sub-windows).
  double D_mix_dem = 0.0, D_mix_dem_err = 0.0;
  int dem_colourings = 1;
  double D_mix_continuum = 0.0;                 // [γ̇d²]
  double relative_error = 0.0;                  // D_mix_continuum / D_mix_dem − 1
  double D_einstein_dem = 0.0, D_einstein_dem_err = 0.0;  // [γ̇d²], from the DEM's MSD
  double relative_error_vs_einstein = 0.0;                // D_mix_continuum / D_einstein_dem − 1
  double D_law = 0.0;                           // [γ̇d²] the law's D for the continuum run
  // Bagnold closures D = b d²γ̇ in the homogeneous cell (σ² = σ0² + 2Dt exactly).
  double bagnold_b = closure::BagnoldDiffusivity::segregation_model_coefficient;
  double bagnold_relative_error = 0.0;
  double bagnold_fitted_b = 0.0, bagnold_fitted_relative_error = 0.0;  // 0 when no fitted b was given
  // RMS difference of the profiles (continuum rebinned to the DEM bins, interpolated in strain).
  std::vector<double> profile_strain, profile_l2_error;
  double profile_l2_error_ballistic = 0.0;  // mean over strains before fickian_from_strain
  double profile_l2_error_fickian = 0.0;    // mean over strains after it
  // The ballistic start: the DEM's Fickian line σ² = σ0² + 2Dt extrapolated back to σ² = 0 crosses
  // at strain `ballistic_delay_strain` (positive: the DEM mixes later than a Fickian model started at
  // strain 0, by about γ̇Ψ, since Δ ∝ τ² < 2Dτ for τ ≲ 2Ψ). σ0² itself is `dem_sigma2_intercept` [d²].
  double dem_sigma2_intercept = 0.0;
  double ballistic_delay_strain = 0.0;
};

// fitted_bagnold_b ≤ 0: no calibrated Bagnold constant to compare.
MixingComparison compare_mixing(const DemMixing& dem, const ContinuumMixing& continuum, double fitted_bagnold_b);

}  // namespace granmix::compare
