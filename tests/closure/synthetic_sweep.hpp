#pragma once
// Synthetic DEM sweeps drawn from the cluster law with known coefficients (paper eq 8) and lognormal
// noise of a stated relative size, for tests that fits recover what they were given.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "closure/calibration.hpp"
#include "closure/paper_law.hpp"

namespace granmix::closure::testing {

// The paper's values by default (§3, closure/paper_law.hpp): α(C) ≈ 0.3 + 0.04C, β(C) ≈ 0.22 + 0.019C,
// exponents 0.5 and 0.75.
struct TrueLaw {
  double alpha0 = paper::alpha0, alpha1 = paper::alpha1, beta0 = paper::beta0, beta1 = paper::beta1;
  double delta_v_exponent = paper::delta_v_exponent, psi_exponent = paper::psi_exponent;
  double alpha(double c) const { return alpha0 + alpha1 * c; }
  double beta(double c) const { return beta0 + beta1 * c; }
};

// A μ(I) rheology of the Jop et al. form and a linear dilatancy, each coefficient linear in C, close to
// what this contact law gives (C = 0: μ = 0.336, 0.392, 0.478, 0.620 at I = 0.05, 0.1, 0.2, 0.5 in
// 100x100 cells).
struct TrueRheology {
  double mu_s0 = 0.27, mu_s1 = 0.02, mu_20 = 0.85, mu_21 = 0.03, i0_0 = 0.3, i0_1 = 0.01;
  double phi_00 = 0.81, phi_01 = -0.004, phi_10 = 0.3, phi_11 = 0.005;
  double friction(double i, double c) const {
    const double s = mu_s0 + mu_s1 * c, l = mu_20 + mu_21 * c;
    return s + (l - s) / (1.0 + (i0_0 + i0_1 * c) / i);
  }
  double packing_fraction(double i, double c) const {
    return phi_00 + phi_01 * c - (phi_10 + phi_11 * c) * i;
  }
  // Stated relative errors of one case (about those of a 40x40, 20-strain run).
  static constexpr double friction_relative_error = 0.01;
  static constexpr double packing_relative_error = 0.001;
};

struct SweepDesign {
  std::vector<double> inertial_numbers{0.02, 0.05, 0.1, 0.2, 0.5};
  std::vector<double> cohesion_numbers{0.0, 2.0, 5.0, 10.0};
  double relative_error = 0.05;  // stated σ/value of every measurement
  double noise_factor = 1.0;     // true scatter = noise_factor × stated error (1: honest errors)
};

// Each measurement is value · exp(noise_factor · relative_error · N(0,1)), stated error relative_error ·
// value.
inline std::vector<CaseMeasurement> synthetic_sweep(const TrueLaw& law, const SweepDesign& design,
                                                    std::mt19937_64& rng, const TrueRheology& rheology = {}) {
  std::normal_distribution<double> normal(0.0, 1.0);
  auto noisy = [&](double value) {
    return value * std::exp(design.noise_factor * design.relative_error * normal(rng));
  };
  std::vector<CaseMeasurement> cases;
  for (double c : design.cohesion_numbers)
    for (double i : design.inertial_numbers) {
      CaseMeasurement m;
      std::ostringstream name;  // (not "I" + std::to_string(...): GCC 12 -Wrestrict false positive)
      name << "I" << i << "_C" << c;
      m.name = name.str();
      m.inertial_number = i;
      m.cohesion_number = c;
      m.grains_x = m.grains_y = 40;
      m.measure_strain = 20;
      m.transient_strain = 5;
      m.seed = 1;
      m.length_y = 42.0;
      m.delta_v = noisy(law.alpha(c) * std::pow(i, -law.delta_v_exponent));
      m.psi = noisy(law.beta(c) * std::pow(i, -law.psi_exponent));
      m.delta_v_err = design.relative_error * m.delta_v;
      m.psi_err = design.relative_error * m.psi;
      // D/(γ̇d²) = (δv/γ̇d)² · I · Ψ/t_i (eq 7 in these units)
      m.d_green_kubo = m.delta_v * m.delta_v * i * m.psi;
      m.d_green_kubo_err = std::sqrt(5.0) * design.relative_error * m.d_green_kubo;
      m.d_einstein = noisy(m.d_green_kubo);
      m.d_einstein_err = design.relative_error * m.d_einstein;
      m.friction = rheology.friction(i, c) * (1.0 + TrueRheology::friction_relative_error * normal(rng));
      m.friction_err = TrueRheology::friction_relative_error * m.friction;
      m.packing_fraction =
          rheology.packing_fraction(i, c) * (1.0 + TrueRheology::packing_relative_error * normal(rng));
      m.packing_fraction_err = TrueRheology::packing_relative_error * m.packing_fraction;
      cases.push_back(m);
    }
  return cases;
}

}  // namespace granmix::closure::testing
