#pragma once
// Order-independent floating-point sums (issue 14): the forces on a grain, the virial and the
// barostat's kinetic sum come out the same bit for bit whatever the order of their terms, so a
// trajectory does not depend on how the grains are split among threads (thread_balance.hpp).
//
// A double x rounded to a multiple of 2^-q, (x + 1.5·2^(52−q)) − 1.5·2^(52−q)
// for |x| < 2^(51−q) (two additions, vectorised), is summed exactly by any sequence of additions whose
// partial sums stay below 2^(53−q): the sum is then the same for any order, any split among threads and
// any SIMD width. Forces and torques take q = 38 (a quantum of 3.6e-12 Pd², against contact forces of
// order 1 Pd² at the imposed pressure; exact while a grain's forces sum below 3.3e4 Pd², ten thousand
// times a typical contact); the virial terms r·f take q = 30 (9.3e-10 Pd³; exact while a sum stays below
// 8.4e6 Pd³, the virial of a cell of about 8e6 grains at the imposed pressure). Beyond those ranges the
// rounding still holds to a double's precision, and only the independence of the order is lost.
namespace granmix::dem {

inline double to_force_quantum(double x) {
  constexpr double shift = 1.5 * 0x1p14;  // 2^(52−38)
  return (x + shift) - shift;
}
inline double to_virial_quantum(double x) {
  constexpr double shift = 1.5 * 0x1p22;  // 2^(52−30)
  return (x + shift) - shift;
}

// A term x of order 1 split into its part on the virial grid (2^-30) and the remainder on a 2^-60 grid:
// summed apart, the two parts give Σx exactly in any order while Σ high stays below 2^23 (8.4e6) and
// Σ low below 2^-7 (each |low| ≤ 2^-31, so ~10^7 terms of one sign), i.e. to ~1e-18 per term, not to the
// virial quantum. For cell-wide means that must not depend on the storage order of the grains (the
// body force's mass-weighted mean, ShearCell).
struct SplitTerm {
  double high, low;
};
inline SplitTerm split_for_exact_sum(double x) {
  constexpr double fine_shift = 1.5 * 0x1p-8;  // 2^(52−60)
  const double high = to_virial_quantum(x);
  return {high, ((x - high) + fine_shift) - fine_shift};  // x − high is exact (|x − high| ≤ 2^-31)
}

}  // namespace granmix::dem
