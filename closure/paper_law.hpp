#pragma once
// The paper's own fits (Macaulay & Rognon, eqs 8 and 10), in one place: the reference every granmix
// calibration is compared with, and the estimate the DEM uses to choose its sampling before it has
// measured anything. Header-only constants and pure functions; units t_i = d √(ρ/P), γ̇ = I/t_i.
#include <cmath>

namespace granmix::closure::paper {

// δv/(γ̇d) ≈ α(C) I^−0.5 and Ψ/t_i ≈ β(C) I^−0.75 with α ≈ 0.3 + 0.04C, β ≈ 0.22 + 0.019C (eq 8, §4).
inline constexpr double alpha0 = 0.3;
inline constexpr double alpha1 = 0.04;
inline constexpr double beta0 = 0.22;
inline constexpr double beta1 = 0.019;
inline constexpr double delta_v_exponent = 0.5;
inline constexpr double psi_exponent = 0.75;

inline double alpha(double cohesion_number) {
  return alpha0 + alpha1 * cohesion_number;
}
inline double beta(double cohesion_number) {
  return beta0 + beta1 * cohesion_number;
}
// δv/(γ̇d) (eq 8).
inline double velocity_fluctuation_over_shear_rate(double inertial_number, double cohesion_number) {
  return alpha(cohesion_number) * std::pow(inertial_number, -delta_v_exponent);
}
// Ψ [t_i] (eq 8).
inline double persistence_time(double inertial_number, double cohesion_number) {
  return beta(cohesion_number) * std::pow(inertial_number, -psi_exponent);
}
// D/(γ̇d²) = α²β I^(1−2a−b) = α²β / I^0.75 (eq 10).
inline double diffusivity_over_shear_rate(double inertial_number, double cohesion_number) {
  const double a = alpha(cohesion_number);
  return a * a * beta(cohesion_number) *
         std::pow(inertial_number, 1.0 - 2.0 * delta_v_exponent - psi_exponent);
}

}  // namespace granmix::closure::paper
