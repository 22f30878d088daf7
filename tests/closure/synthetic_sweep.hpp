#pragma once
// Synthetic DEM sweeps drawn from the cluster law with known coefficients (paper eq 8) and lognormal
// noise of a stated relative size, for tests that fits recover what they were given.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "closure/calibration.hpp"

namespace granmix::closure::testing {

// The paper's values (§3): α(C) ≈ 0.3 + 0.04C, β(C) ≈ 0.22 + 0.019C, exponents 0.5 and 0.75.
struct TrueLaw {
  double alpha0 = 0.3, alpha1 = 0.04, beta0 = 0.22, beta1 = 0.019;
  double delta_v_exponent = 0.5, psi_exponent = 0.75;
  double alpha(double c) const { return alpha0 + alpha1 * c; }
  double beta(double c) const { return beta0 + beta1 * c; }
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
                                                    std::mt19937_64& rng) {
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
      cases.push_back(m);
    }
  return cases;
}

}  // namespace granmix::closure::testing
