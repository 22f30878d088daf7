// Example 03 — compare a continuum run with a DEM run, through the library API.
//
// Reads a finished `granmix shear` run (its mixing profiles and MSD) and a finished `granmix mix` run
// of the same (I, C) and cell, and compares their mixing-zone growth: D_mix from σ²(t) after the
// ballistic start, the relative error of the continuum, Bagnold's error, and the profile error.
//
// Usage: 03_compare_with_dem DEM_RUN_DIR MIX_RUN_DIR
#include <iostream>

#include "compare/mixing_comparison.hpp"

using namespace granmix;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: 03_compare_with_dem DEM_RUN_DIR MIX_RUN_DIR\n";
    return 2;
  }
  try {
    const auto dem = compare::load_dem_mixing(argv[1]);
    const auto continuum = compare::load_continuum_mixing(argv[2]);
    const auto c = compare::compare_mixing(dem, continuum, /*fitted_bagnold_b=*/0.0);
    std::cout << "I = " << dem.inertial_number << ", C = " << dem.cohesion_number << "\n"
              << "Fickian mixing from strain " << c.fickian_from_strain << "\n"
              << "D_mix/(γ̇d²): DEM " << c.D_mix_dem << " ± " << c.D_mix_dem_err << ", continuum " << c.D_mix_continuum
              << " (relative error " << 100 * c.relative_error << "%)\n"
              << "Bagnold b = " << c.bagnold_b << ": relative error " << 100 * c.bagnold_relative_error << "%\n"
              << "profile RMS error " << c.profile_l2_error_ballistic << " before, " << c.profile_l2_error_fickian
              << " after the Fickian onset\n";
  } catch (const std::exception& e) {
    std::cerr << "03_compare_with_dem: " << e.what() << "\n";
    return 2;
  }
}
