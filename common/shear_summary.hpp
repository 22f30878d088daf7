#pragma once
// The summary.json of a `granmix shear` run (layout: docs/dem-output.md), read in one place for every
// C++ reader: the calibration's cases, `granmix compare --dem`, `granmix mix --like`. Throws
// std::invalid_argument naming the file and the first missing or bad key.
#include <cstdint>
#include <filesystem>
#include <string>

namespace granmix::common {

struct ShearSummary {
  // inputs.parameters
  double inertial_number = 0.0;  // I
  double cohesion_number = 0.0;  // C
  int grains_x = 0, grains_y = 0;
  double measure_strain = 0.0, transient_strain = 0.0;
  std::uint64_t seed = 0;
  double modulation = 0.0;           // A of the body-force modulation (0: the homogeneous cell)
  bool has_local_diffusion = false;  // the local_diffusion block of a modulated run (docs/dem-output.md)
  // inputs.box [d]: L_x fixed, L_y the barostat's mean
  double length_x = 0.0, length_y = 0.0;
  // diffusion (paper units: δv/(γ̇d), Ψ/t_i, D/(γ̇d²)); a run stopped before its end has none
  bool has_diffusion = false;
  double delta_v = 0.0, delta_v_err = 0.0, psi = 0.0, psi_err = 0.0;
  double d_einstein = 0.0, d_einstein_err = 0.0, d_green_kubo = 0.0, d_green_kubo_err = 0.0;
  // rheology
  bool has_rheology = false;
  double friction = 0.0, friction_err = 0.0, packing_fraction = 0.0, packing_fraction_err = 0.0;
};

// `require_results`: also require the diffusion and rheology blocks (a finished run's), else only the
// inputs are required and the has_* flags say what the file holds.
ShearSummary read_shear_summary(const std::filesystem::path& summary_json, bool require_results = true);

}  // namespace granmix::common

namespace granmix::common {

// The cell of a `granmix shear` run directory (its summary.json's inputs): L_x, L_y [d] (inputs.box) and
// the grains across y; what `granmix mix --like DIR` and `granmix.mix(like=DIR)` size their grid by.
// Throws std::invalid_argument naming `option` (e.g. "--like"), the file and what is missing or bad.
struct ShearRunCell {
  double length_x = 0.0, length_y = 0.0;
  int grains_y = 0;
};
ShearRunCell read_shear_run_cell(const std::filesystem::path& run_directory, const std::string& option);

}  // namespace granmix::common
