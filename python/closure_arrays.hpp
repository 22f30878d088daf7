#pragma once
// The calibrated law's D on arrays of points, vectorised (python/closure_arrays.cpp). Plain C++: no
// pybind11 or numpy here.
#include <cstddef>

#include "closure/calibrated_law.hpp"

namespace granmix::python {

// What the pass over the points found: whether any is refused by law.diffusivity_at() (I ≤ 0, C < 0, a
// non-finite value, α or β ≤ 0 at C), and how many lie outside the calibrated range.
struct PointsCheck {
  bool any_refused = false;
  std::size_t outside_range = 0;
};

// out[k] = D [d²/t_i] of `law` at (I_k, C_k) in DEM units (d = ρ = P = 1, γ̇ = I), k < n. `inertial` and
// `cohesion` hold n values, or one value used for every point when `one_inertial` / `one_cohesion`.
// Where any point is refused, `out` is meaningless and the caller raises law.diffusivity_at()'s error.
// Agrees with law.diffusivity_at() to the accuracy of glibc's vector pow (libmvec), within 1 ulp of the
// scalar pow.
PointsCheck calibrated_diffusivity(const closure::CalibratedDiffusivity& law, const double* inertial,
                                   bool one_inertial, const double* cohesion, bool one_cohesion, double* out,
                                   std::size_t n);

}  // namespace granmix::python
