#pragma once
// The calibrated cluster law of the paper (eqs 8–10):
//   δv/(γ̇d) = α(C) I^−a,  Ψ/t_i = β(C) I^−b,  α(C) = α0 + α1 C,  β(C) = β0 + β1 C,
//   D = δv² Ψ = d²γ̇ α²β I^(1−2a−b)   (eq 10; a = 0.5, b = 0.75 gives D = d²γ̇ α²β / I^0.75),
// with the cluster reading ℓ = δv/γ̇ (size) and T = Ψ (lifetime), D = (ℓγ̇T)²/T (eq 9).
// t_i = d sqrt(ρ/P) and I = γ̇ t_i. The law refuses I ≤ 0 and C < 0, and says when it is evaluated
// outside the (I, C) range it was calibrated on. In 2D the measured Ψ and D grow with the cell size, so
// the law carries the cell it was calibrated in.
#include <memory>
#include <optional>
#include <string>

#include "closure/cell_size_law.hpp"
#include "closure/diffusivity_law.hpp"
#include "closure/paper_law.hpp"
#include "common/enum_names.hpp"

namespace granmix::closure {

// c(C) = intercept + slope · C, with standard errors.
struct LinearInCohesion {
  double intercept = 0.0;
  double intercept_err = 0.0;
  double slope = 0.0;
  double slope_err = 0.0;
  double at(double cohesion_number) const { return intercept + slope * cohesion_number; }
};

// The (I, C) box the calibration runs covered.
struct CalibrationRange {
  double inertial_min = 0.0;
  double inertial_max = 0.0;
  double cohesion_min = 0.0;
  double cohesion_max = 0.0;
  bool contains(double inertial_number, double cohesion_number) const {  // inline: array loops vectorise it
    return inertial_number >= inertial_min && inertial_number <= inertial_max &&
           cohesion_number >= cohesion_min && cohesion_number <= cohesion_max;
  }
  void validate() const;  // 0 < I_min ≤ I_max, 0 ≤ C_min ≤ C_max, all finite
};

// The DEM cell the calibration was measured in: grains across x and y, and the range of the cell
// height L_y [d] over the runs (L_y follows the packing fraction, which depends on I and C).
struct CalibrationCell {
  int grains_x = 0;
  int grains_y = 0;
  double length_y_min = 0.0;
  double length_y_max = 0.0;
  std::string describe() const;  // e.g. "40x40 grains, L_y = 41.2..43.0 d"
  void validate() const;
};

// Which exponents the law uses: the paper's fixed (0.5, 0.75) or those fitted freely.
enum class ExponentChoice { paper_fixed, fitted_free };
inline constexpr common::EnumName<ExponentChoice> exponent_choice_names[] = {
    {ExponentChoice::paper_fixed, "paper_fixed"}, {ExponentChoice::fitted_free, "fitted_free"}};
std::string to_string(ExponentChoice choice);  // its name in exponent_choice_names

struct CalibratedLawParameters {
  // The paper's exponents (eq 8), used with ExponentChoice::paper_fixed.
  static constexpr double paper_delta_v_exponent = paper::delta_v_exponent;
  static constexpr double paper_psi_exponent = paper::psi_exponent;

  LinearInCohesion alpha;                            // δv prefactor α(C) [-]
  LinearInCohesion beta;                             // Ψ prefactor β(C) [-]
  double delta_v_exponent = paper_delta_v_exponent;  // a in δv/(γ̇d) = α I^−a
  double psi_exponent = paper_psi_exponent;          // b in Ψ/t_i = β I^−b
  ExponentChoice exponents = ExponentChoice::paper_fixed;
  CalibrationRange range;
  CalibrationCell cell;
  // How D carries to another cell size (cell_size_law.hpp), when the closure was given one.
  std::optional<CellSizeLaw> cell_size_law;

  // Throws std::invalid_argument naming the key, value and valid range: finite coefficients, α and β
  // positive over the calibrated C range, exponents finite.
  void validate() const;
};

// Everything the law says at one state (DEM units, or any consistent units of d, ρ, P).
struct ClusterLawValues {
  double inertial_number = 0.0;         // I = γ̇ d sqrt(ρ/P)
  double velocity_fluctuation = 0.0;    // δv [d/t_i] (eq 8)
  double persistence_time = 0.0;        // Ψ [t_i] (eq 8)
  double cluster_size = 0.0;            // ℓ = δv/γ̇ [d] (eq 9)
  double cluster_lifetime = 0.0;        // T = Ψ [t_i] (eq 9)
  double diffusivity = 0.0;             // D = δv²Ψ [d²/t_i] (eq 10)
  bool inside_calibrated_range = true;  // (I, C) inside CalibrationRange
};

// eq 10 written as D = d²γ̇ α²β I^(1−2a−b), given scale = d²γ̇ and power = I^(1−2a−b); it equals δv²Ψ
// since γ̇ t_i = I. The one place the product is written, for the law and for array evaluations of it.
inline double eq10_diffusivity(double scale, double alpha, double beta, double power) {
  return scale * alpha * alpha * beta * power;
}

class CalibratedDiffusivity final : public DiffusivityLaw {
 public:
  explicit CalibratedDiffusivity(CalibratedLawParameters parameters);

  // D [d²/t_i], eq 10. Throws std::invalid_argument for I ≤ 0 or C < 0 (or an invalid state).
  double diffusivity(const LocalFlowState& state) const override;
  std::string name() const override;
  // D [d²/t_i] at (I, C) in DEM units (d = ρ = P = 1, so γ̇ = I): the value and the errors of diffusivity()
  // for that state, at one pow instead of evaluate()'s three (for many points: the Python package).
  double diffusivity_at(double inertial_number, double cohesion_number) const;
  // 1 − 2a − b, the exponent of I in D/(d²γ̇) (eq 10).
  double diffusivity_exponent() const {
    return 1.0 - 2.0 * parameters_.delta_v_exponent - parameters_.psi_exponent;
  }

  // All of δv, Ψ, ℓ, T, D and the range flag at once.
  ClusterLawValues evaluate(const LocalFlowState& state) const;
  double velocity_fluctuation(const LocalFlowState& state) const {
    return evaluate(state).velocity_fluctuation;
  }
  double persistence_time(const LocalFlowState& state) const { return evaluate(state).persistence_time; }
  double cluster_size(const LocalFlowState& state) const { return evaluate(state).cluster_size; }
  double cluster_lifetime(const LocalFlowState& state) const { return evaluate(state).cluster_lifetime; }
  // False when (I, C) lies outside the calibrated range (the value is then an extrapolation).
  bool inside_calibrated_range(const LocalFlowState& state) const;

  const CalibratedLawParameters& parameters() const { return parameters_; }
  const CalibrationCell& calibration_cell() const { return parameters_.cell; }
  const CalibrationRange& calibration_range() const { return parameters_.range; }

 private:
  CalibratedLawParameters parameters_;
};

// The calibrated law carried to a square cell of `grains` across by the cell-size law it carries
// (cell_size_law.hpp): D = D_cal · F(I, C; N, N_cal), N_cal = the calibration cell's grains_y. Throws
// std::invalid_argument when the law carries no cell-size law or N <= 0.
class CellSizeScaledDiffusivity final : public DiffusivityLaw {
 public:
  CellSizeScaledDiffusivity(std::unique_ptr<CalibratedDiffusivity> law, double grains);
  double diffusivity(const LocalFlowState& state) const override;
  std::string name() const override;
  double factor(double inertial_number, double cohesion_number) const;      // F = D(N)/D(N_cal)
  double factor_err(double inertial_number, double cohesion_number) const;  // from the shapes' errors
  double grains() const { return grains_; }
  double calibration_grains() const { return law_->calibration_cell().grains_y; }
  const CalibratedDiffusivity& calibrated() const { return *law_; }
  const CellSizeLaw& cell_size_law() const { return *law_->parameters().cell_size_law; }

 private:
  std::unique_ptr<CalibratedDiffusivity> law_;
  double grains_;
};

}  // namespace granmix::closure
