#pragma once
// The local rheology calibrated from the same sweep as the diffusivity law (issue 10): the friction
// coefficient μ = τ/P and the packing fraction φ of steady homogeneous shear, as functions of I and C,
//   μ(I, C) = μ_s(C) + (μ_2(C) − μ_s(C)) / (1 + I_0(C)/I)     (the μ(I) form of Jop, Forterre &
//                                                             Pouliquen 2006: μ_s at I → 0, μ_2 at I → ∞)
//   φ(I, C) = φ_0(C) − φ_1(C) I                               (dilatancy, linear over I = 0.01–0.5),
// every coefficient linear in C, c(C) = c0 + c1 C. A heterogeneous flow is then predicted from its
// stress alone: I(y) from μ(y) = τ(y)/P by inverting μ(I, C), φ(y) = φ(I(y), C), D(y) = D(I(y), C).
#include <optional>
#include <span>

#include "closure/calibrated_law.hpp"
#include "closure/fits.hpp"

namespace granmix::closure {

struct RheologyLaw {
  LinearInCohesion friction_static;  // μ_s(C) [-]
  LinearInCohesion friction_limit;   // μ_2(C) [-]
  LinearInCohesion inertial_scale;   // I_0(C) [-]
  LinearInCohesion packing_dense;    // φ_0(C) [-]
  LinearInCohesion packing_slope;    // φ_1(C) [-]
  CalibrationRange range;            // the (I, C) of the cases it was fitted to

  double friction(double inertial_number, double cohesion_number) const;
  double packing_fraction(double inertial_number, double cohesion_number) const;
  // The inverse of μ(I, C): I = I_0 (μ − μ_s)/(μ_2 − μ). Empty where no I gives μ: μ ≤ μ_s (the
  // material does not flow there: a plug) or μ ≥ μ_2.
  std::optional<double> inertial_number(double friction, double cohesion_number) const;
  // Throws std::invalid_argument naming the key: finite coefficients, μ_s < μ_2 and I_0 > 0 and
  // φ_0 in (0, 1) over the calibrated C range.
  void validate() const;
};

// One homogeneous case: its (I, C), μ and φ with standard errors.
struct RheologyObservation {
  double inertial_number = 0.0, cohesion_number = 0.0;
  double friction = 0.0, friction_err = 0.0;
  double packing_fraction = 0.0, packing_fraction_err = 0.0;
};

struct RheologyFit {
  RheologyLaw law;
  FitQuality friction_quality, packing_quality;
};

// Weighted least squares over all cases at once: μ by Levenberg–Marquardt on its six coefficients, φ
// linearly on its four. Errors from the covariance, scaled by sqrt(χ²/ν) when that exceeds 1 (as
// fits.hpp). Needs at least 2 distinct C and 7 cases with 3 distinct I; throws std::invalid_argument.
RheologyFit fit_rheology(std::span<const RheologyObservation> cases, const CalibrationRange& range);

}  // namespace granmix::closure
