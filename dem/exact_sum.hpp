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

}  // namespace granmix::dem
