#pragma once
// Weighted least-squares fits used by the closure calibration (paper eq 8 and the α(C), β(C) lines).
// Every fit returns standard errors from its parameter covariance (X^T W X)^-1. When the residual
// scatter exceeds what the stated errors allow (reduced χ² > 1) the covariance is multiplied by the
// reduced χ², i.e. the errors by sqrt(χ²/ν), so the reported errors are never smaller than the scatter
// of the data says they must be. With χ²/ν ≤ 1 the stated errors are trusted as they are.
// Eigen stays inside fits.cpp.
#include <optional>
#include <span>
#include <vector>

namespace granmix::closure {

// One measured point y(x) with the standard error of y (same unit as y).
struct Observation {
  double x = 0.0;
  double y = 0.0;
  double y_err = 0.0;
};

// Goodness of fit shared by every fit.
struct FitQuality {
  double chi_square = 0.0;     // Σ (residual/σ)² with the stated errors
  int degrees_of_freedom = 0;  // points − free parameters
  // χ²/ν; NaN when ν = 0 (an exactly determined fit cannot judge its errors).
  double reduced_chi_square() const;
  // Factor applied to the covariance-derived errors: sqrt(max(1, χ²/ν)); 1 when ν = 0.
  double error_scale() const;
};

// y = prefactor · x^(−exponent), fitted as a straight line in log y vs log x, with weights 1/σ_log²
// where σ_log = y_err / y (first-order error of log y). Exponent reported as a positive number when
// y decreases with x (paper eq 8: δv/(γ̇d) = α I^−a, Ψ/t_i = β I^−b).
struct PowerLawFit {
  double prefactor = 0.0;
  double prefactor_err = 0.0;  // first-order: prefactor · σ(log prefactor)
  double exponent = 0.0;
  double exponent_err = 0.0;  // 0 when the exponent was fixed
  bool exponent_fixed = false;
  FitQuality quality;
};

// Needs y > 0, y_err > 0 and finite for every point; at least 1 point with a fixed exponent, at least
// 2 distinct x with a free one. Throws std::invalid_argument naming the bad point otherwise.
PowerLawFit fit_power_law(std::span<const Observation> points, std::optional<double> fixed_exponent = {});

// y = intercept + slope · x, weighted by 1/y_err² (α(C) = α0 + α1 C, β(C) = β0 + β1 C, paper §3).
struct LinearFit {
  double intercept = 0.0;
  double intercept_err = 0.0;
  double slope = 0.0;
  double slope_err = 0.0;
  double covariance = 0.0;  // cov(intercept, slope), scaled like the errors
  FitQuality quality;
};

// Needs at least 2 distinct x and y_err > 0 everywhere.
LinearFit fit_line(std::span<const Observation> points);

// Weighted mean of y (a constant model, e.g. Bagnold's D = b d²γ̇, paper eq 1), errors scaled like the
// other fits: a large χ²/ν says the data are not constant.
struct ConstantFit {
  double value = 0.0;
  double value_err = 0.0;
  FitQuality quality;
};
ConstantFit fit_constant(std::span<const Observation> points);

// Several power laws y_k = prefactor_k · x^(−exponent) sharing one exponent (one group per cohesion
// level), fitted jointly in log-log. Each group needs at least one point, and the whole set at least
// two distinct x within some group.
struct SharedExponentFit {
  std::vector<double> prefactor;
  std::vector<double> prefactor_err;
  double exponent = 0.0;
  double exponent_err = 0.0;
  FitQuality quality;
};
SharedExponentFit fit_shared_exponent(const std::vector<std::vector<Observation>>& groups);
}  // namespace granmix::closure
