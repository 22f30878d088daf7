#pragma once
// How D carries from the calibration cell to another cell (issue 11, docs/finite-size.md). In the 2D
// sheared cell D does not converge with the cell side L up to L = 140 grains: D_E ∝ L^p with p = 0.43 ±
// 0.02 at I = 0.1, C = 0 and 0.28 ± 0.05 at C = 5 (power law χ²/ν 3.0/3; D_∞ + a/L and a + b ln L are
// rejected). A closure that carries this law can be used at another size:
//   D(N) = D(N_cal) (N/N_cal)^p(C),  N grains across the cell (square cells),
// with p(C) interpolated linearly in C between the measured levels and held constant beyond them
// (stated as an extrapolation). Measured at one I; its I-dependence is not (yet) known.
#include <string>
#include <vector>

namespace granmix::closure {

struct CellSizeExponent {
  double cohesion_number = 0.0;  // C of the finite-size series
  double inertial_number = 0.0;  // I of the series
  double exponent = 0.0;         // p in D ∝ L^p
  double exponent_err = 0.0;     // standard error of p
};

struct CellSizeLaw {
  std::vector<CellSizeExponent> exponents;    // sorted by C, distinct C
  double grains_min = 0.0, grains_max = 0.0;  // the cell sides the series covered [grains]
  std::string source;                         // where it was measured (script, doc)

  // Throws std::invalid_argument naming the key: at least one level, finite p, p_err >= 0, distinct C
  // sorted ascending, 0 < grains_min <= grains_max.
  void validate() const;
  // p(C) and its error, linearly interpolated between levels, constant outside them.
  double exponent_at(double cohesion_number) const;
  double exponent_err_at(double cohesion_number) const;
  // D(N)/D(N_cal) = (N/N_cal)^p(C).
  double factor(double cohesion_number, double grains_ratio) const;
  // Its standard error from p's: factor · |ln ratio| · σ_p.
  double factor_err(double cohesion_number, double grains_ratio) const;
  // True when C lies within the measured levels and N within [grains_min, grains_max].
  bool covers(double cohesion_number, double grains) const;
};

}  // namespace granmix::closure
