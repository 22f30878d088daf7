#pragma once
// Calibration of the cluster law from a sweep of DEM runs over (I, C) (paper eqs 8–10, DESIGN.md §2):
// per cohesion level, log-log fits of δv/(γ̇d) and Ψ/t_i against I with the paper's exponents fixed and
// with free exponents; α(C), β(C) as weighted lines through the fixed-exponent prefactors; common free
// exponents (one a and one b for all C, each C its own prefactor) with their own α(C), β(C) lines;
// Bagnold's constant b (D = b d²γ̇, eq 1) as a weighted mean of D_einstein/(γ̇d²). Every coefficient
// has a standard error (fits.hpp) and a bootstrap percentile interval from resampling the cases within
// each cohesion level.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "closure/calibrated_law.hpp"
#include "closure/fits.hpp"
#include "closure/rheology.hpp"

namespace granmix::closure {

// One finished DEM run (the `granmix shear` summary.json), in the units it reports.
struct CaseMeasurement {
  std::string name;              // case folder name, e.g. I0.05_C2
  double inertial_number = 0.0;  // I [-]
  double cohesion_number = 0.0;  // C [-]
  int grains_x = 0;
  int grains_y = 0;
  double measure_strain = 0.0;    // measured strain [-]
  double transient_strain = 0.0;  // discarded strain [-]
  std::uint64_t seed = 0;
  double length_y = 0.0;  // mean L_y [d]
  double delta_v = 0.0;   // δv/(γ̇d) (eq 4)
  double delta_v_err = 0.0;
  double psi = 0.0;  // Ψ/t_i (eq 5)
  double psi_err = 0.0;
  double d_einstein = 0.0;  // D_einstein/(γ̇d²) (eq 6)
  double d_einstein_err = 0.0;
  double d_green_kubo = 0.0;  // D_green_kubo/(γ̇d²) (eq 7); δv²Ψ/(γ̇d²) = (δv/γ̇d)² · I · Ψ/t_i
  double d_green_kubo_err = 0.0;
  double friction = 0.0;  // μ = τ/P (summary rheology.mu)
  double friction_err = 0.0;
  double packing_fraction = 0.0;  // φ
  double packing_fraction_err = 0.0;
};

struct CalibrationOptions {
  // 2000 resamples put the Monte-Carlo error of a 2.5% percentile at about sqrt(0.025·0.975/2000) ≈ 0.35%
  // in probability, well below the width of the interval it locates.
  int bootstrap_resamples = 2000;
  std::uint64_t bootstrap_seed = 20240501;
  double confidence = 0.95;  // bootstrap interval coverage
  void validate() const;     // resamples >= 0, 0 < confidence < 1
};

// Fits at one cohesion level.
struct CohesionLevelFit {
  double cohesion_number = 0.0;
  int cases = 0;
  PowerLawFit delta_v_fixed;                // δv/(γ̇d) = α I^−0.5
  PowerLawFit psi_fixed;                    // Ψ/t_i = β I^−0.75
  std::optional<PowerLawFit> delta_v_free;  // δv/(γ̇d) = α I^−a (needs 2 distinct I)
  std::optional<PowerLawFit> psi_free;      // Ψ/t_i = β I^−b
};

// Percentile interval from the bootstrap; empty when resampling was off.
struct Interval {
  double low = 0.0;
  double high = 0.0;
};

struct BootstrapIntervals {
  int resamples = 0;  // accepted resamples
  int rejected = 0;   // resamples whose fits were degenerate (e.g. one distinct I), drawn again
  Interval alpha0, alpha1, beta0, beta1;    // fixed exponents
  Interval delta_v_exponent, psi_exponent;  // common free exponents a, b
  Interval alpha0_free, alpha1_free, beta0_free, beta1_free;
  Interval bagnold_b;
};

// The laws a calibration offers for D (the cluster law, eq 10, with the paper's or the free exponents,
// and Bagnold's D = b d²γ̇, eq 1), one table for their names, parsing and printing.
enum class DiffusivityLawKind { paper_exponents, free_exponents, bagnold };
struct DiffusivityLawName {
  DiffusivityLawKind kind;
  const char* name;         // as on the command line and in closure.json
  const char* description;  // for help texts
};
inline constexpr DiffusivityLawName diffusivity_law_names[] = {
    {DiffusivityLawKind::paper_exponents, "paper", "eq 10 with the paper's exponents 0.5, 0.75"},
    {DiffusivityLawKind::free_exponents, "free", "eq 10 with the fitted exponents"},
    {DiffusivityLawKind::bagnold, "bagnold", "D = b d^2 gamma_dot with the fitted b (eq 1)"},
};
std::string to_string(DiffusivityLawKind kind);

// How well each law reproduces the cases' own D_einstein, so that a closure can say which of its laws
// to use by default: χ² = Σ ((D_law − D_E)/σ_E)² over every case with the measured errors, ν = cases −
// the law's fitted coefficients (paper: α0, α1, β0, β1; free: the same and a, b; Bagnold: b). The laws
// are fitted to δv and Ψ (eq 8), not to D, so this is a test of each on data it was not fitted to (only
// Bagnold's b is fitted to D_E itself). `preferred` has the lowest χ²/ν.
struct LawSelection {
  FitQuality paper, free, bagnold;
  DiffusivityLawKind preferred = DiffusivityLawKind::paper_exponents;
  const FitQuality& quality(DiffusivityLawKind kind) const;
};

struct Calibration {
  std::vector<CaseMeasurement> cases;
  std::vector<CohesionLevelFit> per_cohesion;  // sorted by C
  LinearFit alpha;                             // α(C) = α0 + α1 C from the fixed-exponent fits (eq 8)
  LinearFit beta;                              // β(C) = β0 + β1 C
  SharedExponentFit delta_v_shared;            // common free a, per-C α
  SharedExponentFit psi_shared;                // common free b, per-C β
  LinearFit alpha_free;                        // α(C) line under the free exponent a
  LinearFit beta_free;                         // β(C) line under the free exponent b
  ConstantFit bagnold;                         // b in D = b d²γ̇ (eq 1), from D_einstein
  LawSelection law_selection;                  // which of the three reproduces D_einstein best
  CalibrationRange range;
  CalibrationCell cell;
  // The finite-size law measured elsewhere (validation/finite_size.py) that the closure carries, so it
  // can be used at another cell size; set by the caller (`granmix calibrate --cell-size-law FILE`).
  std::optional<CellSizeLaw> cell_size_law;
  BootstrapIntervals bootstrap;
  CalibrationOptions options;
  // μ(I, C) and φ(I, C) of the same cases (rheology.hpp); empty when the cases cannot constrain it
  // (fewer than 7, or fewer than 3 distinct I), and then `rheology_note` says why.
  std::optional<RheologyFit> rheology;
  std::string rheology_note;

  // The law with the paper's exponents (α, β lines) or the free ones (α_free, β_free, a, b).
  CalibratedLawParameters law(ExponentChoice choice) const;
};

// Needs at least two distinct cohesion levels, every case with positive, finite values and errors, and
// every case from the same cell (grains_x, grains_y); throws std::invalid_argument naming the case.
Calibration calibrate(std::vector<CaseMeasurement> cases, const CalibrationOptions& options = {});

}  // namespace granmix::closure
