// D of the calibrated law on arrays, one pow per point in SIMD, with the checks in the same pass. numpy
// evaluates the same formula with a vectorised pow (SVML on AVX-512 machines); a scalar pow loop is three
// times slower than that (15 ms against 5 ms for 10^6 points on the 2-core test machine), so the loop
// below is vectorised with glibc's vector math library.
#include "python/closure_arrays.hpp"

#include <cmath>
#include <limits>

#if defined(GRANMIX_HAVE_LIBMVEC) && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
// libmvec provides SIMD variants of pow (_ZGV{b,c,d,e}N*vv_pow); glibc's <math.h> declares them only
// under -ffast-math, whose other licences (no NaN, reassociation) the law must not take. Declaring the
// variants here lets GCC vectorise the loop with -fopenmp-simd alone.
extern "C" double pow(double, double) noexcept __attribute__((simd("notinbranch")));
#endif

namespace granmix::python {

namespace {

template <bool OneInertial, bool OneCohesion>
PointsCheck eq10_loop(const closure::CalibratedDiffusivity& law, const double* __restrict inertial,
                      const double* __restrict cohesion, double* __restrict out, std::size_t n) {
  const auto& p = law.parameters();
  const closure::LinearInCohesion alpha = p.alpha, beta = p.beta;
  const closure::CalibrationRange range = p.range;
  const double exponent = law.diffusivity_exponent();
  constexpr double largest = std::numeric_limits<double>::max();  // x <= largest: finite and not NaN
  int refused = 0;
  std::size_t outside = 0;
#pragma omp simd reduction(| : refused) reduction(+ : outside)
  for (std::size_t k = 0; k < n; ++k) {
    const double i = OneInertial ? inertial[0] : inertial[k];
    const double c = OneCohesion ? cohesion[0] : cohesion[k];
    const double a = alpha.at(c), b = beta.at(c);
    refused |= !(i > 0.0 && i <= largest && c >= 0.0 && c <= largest && a > 0.0 && b > 0.0);
    outside += range.contains(i, c) ? 0 : 1;
    // d = 1 and γ̇ = I, so d²γ̇ = I (as in CalibratedDiffusivity::diffusivity_at).
    out[k] = closure::eq10_diffusivity(i, a, b, pow(i, exponent));
  }
  return {refused != 0, outside};
}

}  // namespace

PointsCheck calibrated_diffusivity(const closure::CalibratedDiffusivity& law, const double* inertial,
                                   bool one_inertial, const double* cohesion, bool one_cohesion, double* out,
                                   std::size_t n) {
  if (one_inertial && one_cohesion) return eq10_loop<true, true>(law, inertial, cohesion, out, n);
  if (one_inertial) return eq10_loop<true, false>(law, inertial, cohesion, out, n);
  if (one_cohesion) return eq10_loop<false, true>(law, inertial, cohesion, out, n);
  return eq10_loop<false, false>(law, inertial, cohesion, out, n);
}

}  // namespace granmix::python
