// Example 04 — embedding the closure's D(I, C) in your own solver.
//
// A continuum segregation/mixing code knows its local shear rate γ̇, pressure P, grain size d and
// density ρ, and the cohesion number C of its material. It asks the closure for the shear-induced
// diffusivity there (paper eq 10, D = d²γ̇ α²β / I^0.75 with I = γ̇ d √(ρ/P)). Here in SI units for a
// 2 mm glass-bead flow, to show that the law is dimensionally consistent away from granmix's units.
//
// Usage: 04_embed_closure closure.json
#include <iostream>

#include "closure/calibrated_law.hpp"
#include "closure/closure_file.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: 04_embed_closure closure.json\n";
    return 2;
  }
  using namespace granmix::closure;
  try {
    const auto law = load_closure(argv[1]);  // any DiffusivityLaw: calibrated, Bagnold or constant
    const auto* calibrated = dynamic_cast<const CalibratedDiffusivity*>(law.get());
    std::cout << "closure: " << law->name() << "\n";
    std::cout << "  gamma_dot [1/s]   I        D [m^2/s]     D/(gamma_dot d^2)  in calibrated range\n";
    for (double shear_rate : {1.0, 5.0, 20.0, 100.0}) {
      LocalFlowState state;
      state.shear_rate = shear_rate;  // [1/s]
      state.pressure = 500.0;         // [Pa]
      state.grain_diameter = 2e-3;    // [m]
      state.density = 2500.0;         // [kg/m^3]
      state.cohesion_number = 0.0;
      const double D = law->diffusivity(state);  // [m^2/s]
      const bool inside = calibrated ? calibrated->inside_calibrated_range(state) : true;
      std::cout << "  " << shear_rate << "\t\t" << state.inertial_number() << "\t" << D << "\t"
                << D / (shear_rate * state.grain_diameter * state.grain_diameter) << "\t\t"
                << (inside ? "yes" : "no (extrapolated)") << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "04_embed_closure: " << e.what() << "\n";
    return 2;
  }
}
