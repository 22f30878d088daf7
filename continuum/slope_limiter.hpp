#pragma once
// TVD slope limiters for MUSCL reconstruction. Arguments are the backward and forward differences of
// cell averages, c_i − c_{i−1} and c_{i+1} − c_i; the result is the limited slope per cell width, so the
// reconstruction in cell i is c_i + slope·ξ with ξ ∈ [−½, ½]. All of them return 0 at extrema, which
// keeps face values inside the range of the neighbouring cells (Sweby's TVD region).
#include <algorithm>
#include <cmath>

#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

inline double limited_slope(Reconstruction scheme, double backward, double forward) {
  if (scheme == Reconstruction::upwind || backward * forward <= 0.0) return 0.0;
  const double sign = backward > 0.0 ? 1.0 : -1.0;
  const double a = std::abs(backward), b = std::abs(forward);
  switch (scheme) {
    case Reconstruction::minmod: return sign * std::min(a, b);
    case Reconstruction::van_leer: return sign * 2.0 * a * b / (a + b);
    case Reconstruction::monotonized_central: return sign * std::min({2.0 * a, 2.0 * b, 0.5 * (a + b)});
    case Reconstruction::upwind: break;
  }
  return 0.0;
}

}  // namespace granmix::continuum

namespace granmix::continuum {

// Partial derivatives (∂slope/∂backward, ∂slope/∂forward) of limited_slope, for Newton Jacobians. At the
// switching points of a limiter the one-sided derivative of the active branch is returned.
struct SlopeDerivatives {
  double backward = 0.0;
  double forward = 0.0;
};

inline SlopeDerivatives limited_slope_derivatives(Reconstruction scheme, double backward, double forward) {
  if (scheme == Reconstruction::upwind || backward * forward <= 0.0) return {};
  const double a = std::abs(backward), b = std::abs(forward);
  switch (scheme) {
    case Reconstruction::minmod: return a < b ? SlopeDerivatives{1.0, 0.0} : SlopeDerivatives{0.0, 1.0};
    case Reconstruction::van_leer: {
      const double sum = backward + forward;
      return {2.0 * forward * forward / (sum * sum), 2.0 * backward * backward / (sum * sum)};
    }
    case Reconstruction::monotonized_central: {
      const double centred = 0.5 * (a + b);
      if (centred <= 2.0 * a && centred <= 2.0 * b) return {0.5, 0.5};
      return a < b ? SlopeDerivatives{2.0, 0.0} : SlopeDerivatives{0.0, 2.0};
    }
    case Reconstruction::upwind: break;
  }
  return {};
}

}  // namespace granmix::continuum
