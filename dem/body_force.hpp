#pragma once
// The modulated body force of the heterogeneous shear cell (DESIGN.md §7, issue 10): every grain feels
// f_x = m G [sin(2πy/L_y) − s̄] on top of the Lees–Edwards shear, s̄ the mass-weighted mean of the sine
// over the grains (so the net force is exactly zero and the total momentum does not wander). In steady
// state dτ/dy = −ρφG sin(2πy/L_y), so
//   τ(y)/P = μ0 + A cos(2πy/L_y),   A = φρG L_y/(2πP),
// while σ_yy = P stays uniform (no force in y), and through μ(I) the inertial number varies with height.
// φ L_y = (grain area)/L_x is fixed by the grains and the cell width, so a given A is one constant G:
//   G = 2π A P L_x / (ρ · grain area)   [d/t_i² in the units d = ρ = P = 1].
#include <cmath>
#include <numbers>

namespace granmix::dem {

// Before a run, the local rheology predicts where the modulated flow would stop. This contact law's
// μ(I) at C = 0 is linear over I = 0.01–0.3: μ = 0.282 + 0.903 I (40x40 cells, docs/dem-validation.md).
// With a mean inertial number I (the Lees–Edwards shear; ⟨γ̇(y)⟩ = γ̇) and τ/P = μ0 + A cos, the
// local inertial number is I(y) ≈ I + (A/b) cos(2πy/L_y). Cohesion raises μ_s but hardly b, so the
// estimate is used at every C; the measured profiles then give the real I(y).
inline constexpr double rheology_estimate_friction_slope = 0.903;  // b = dμ/dI
// Below this I the flow leaves the dense inertial regime the paper covers (I ≥ 5e-3) for the
// quasi-static one, where shear localises: the modulated cell must keep I(y) above it everywhere.
inline constexpr double quasi_static_inertial_number = 5e-3;

// Smallest local inertial number the estimate predicts for mean I and modulation A.
inline double predicted_min_inertial_number(double inertial_number, double modulation) {
  return inertial_number - modulation / rheology_estimate_friction_slope;
}
// Largest modulation that keeps the predicted I(y) above the quasi-static bound.
inline double max_flowing_modulation(double inertial_number) {
  return rheology_estimate_friction_slope * (inertial_number - quasi_static_inertial_number);
}

// G [d/t_i²] giving stress modulation A [-] in a cell of width L_x [d] holding discs of total area
// `grain_area` [d²] (per unit depth d).
inline double body_force_per_mass(double modulation, double length_x, double grain_area) {
  return 2.0 * std::numbers::pi * modulation * length_x / grain_area;
}

// sin θ for θ ∈ [0, 2π) to within 2 ulp, as a branch-free polynomial the compiler vectorises (libm's
// sin is a scalar call, 15 ns a grain, a tenth of a step). θ is reduced to r ∈ [−π/4, π/4] around the
// nearest multiple of π/2, then sin or cos of r by their Taylor series to r¹⁷/r¹⁶ (truncation below
// (π/4)¹⁹/19! ≈ 1e-19), with the quadrant's sign.
inline double periodic_sine(double theta) {
  constexpr double half_pi = 0.5 * std::numbers::pi;
  const double quadrant = std::nearbyint(theta / half_pi);
  // Two-part π/2 (Cody–Waite), so the reduction keeps full precision for θ up to 2π.
  constexpr double half_pi_high = 1.5707963267948966;
  constexpr double half_pi_low = 6.123233995736766e-17;
  const double r = (theta - quadrant * half_pi_high) - quadrant * half_pi_low;
  const double r2 = r * r;
  const double sine =
      r * (1.0 + r2 * (-1.0 / 6 +
                       r2 * (1.0 / 120 +
                             r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                                                       r2 * (-1.0 / 39916800 +
                                                             r2 * (1.0 / 6227020800 +
                                                                   r2 * (-1.0 / 1307674368000 +
                                                                         r2 * (1.0 / 355687428096000)))))))));
  const double cosine =
      1.0 + r2 * (-0.5 + r2 * (1.0 / 24 +
                               r2 * (-1.0 / 720 +
                                     r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                                                               r2 * (1.0 / 479001600 +
                                                                     r2 * (-1.0 / 87178291200 +
                                                                           r2 * (1.0 / 20922789888000))))))));
  // quadrant q mod 4: sin θ = sin r, cos r, −sin r, −cos r.
  const int q = static_cast<int>(quadrant) & 3;
  const double value = (q & 1) ? cosine : sine;
  return (q & 2) ? -value : value;
}

}  // namespace granmix::dem
