#include "closure/calibrated_law.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/number_format.hpp"

namespace granmix::closure {

namespace {

std::string number(double value) {
  return common::format_number(value, 10);
}

void require_finite(const std::string& key, double value) {
  if (!std::isfinite(value))
    throw std::invalid_argument(key + " = " + number(value) + " is invalid; valid range: finite");
}

}  // namespace

void CalibrationRange::validate() const {
  for (const auto& [key, value] :
       {std::pair{"range.I_min", inertial_min}, std::pair{"range.I_max", inertial_max},
        std::pair{"range.C_min", cohesion_min}, std::pair{"range.C_max", cohesion_max}})
    require_finite(key, value);
  if (!(inertial_min > 0.0))
    throw std::invalid_argument("range.I_min = " + number(inertial_min) + " is invalid; valid range: > 0");
  if (!(inertial_max >= inertial_min))
    throw std::invalid_argument("range.I_max = " + number(inertial_max) +
                                " is invalid; valid range: >= I_min = " + number(inertial_min));
  if (!(cohesion_min >= 0.0))
    throw std::invalid_argument("range.C_min = " + number(cohesion_min) + " is invalid; valid range: >= 0");
  if (!(cohesion_max >= cohesion_min))
    throw std::invalid_argument("range.C_max = " + number(cohesion_max) +
                                " is invalid; valid range: >= C_min = " + number(cohesion_min));
}

std::string CalibrationCell::describe() const {
  std::ostringstream out;
  out.precision(4);
  out << grains_x << "x" << grains_y << " grains, L_y = " << length_y_min;
  if (length_y_max != length_y_min) out << ".." << length_y_max;
  out << " d";
  return out.str();
}

void CalibrationCell::validate() const {
  if (grains_x < 1)
    throw std::invalid_argument("calibration_cell.grains_x = " + std::to_string(grains_x) +
                                " is invalid; valid range: >= 1");
  if (grains_y < 1)
    throw std::invalid_argument("calibration_cell.grains_y = " + std::to_string(grains_y) +
                                " is invalid; valid range: >= 1");
  require_finite("calibration_cell.Ly_min", length_y_min);
  require_finite("calibration_cell.Ly_max", length_y_max);
  if (!(length_y_min > 0.0) || !(length_y_max >= length_y_min))
    throw std::invalid_argument("calibration_cell.Ly_min..Ly_max = " + number(length_y_min) + ".." +
                                number(length_y_max) + " is invalid; valid range: 0 < Ly_min <= Ly_max");
}

std::string to_string(ExponentChoice choice) {
  return common::enum_name<ExponentChoice>(exponent_choice_names, choice);
}

void CalibratedLawParameters::validate() const {
  if (cell_size_law) cell_size_law->validate();
  require_finite("alpha.a0", alpha.intercept);
  require_finite("alpha.a1", alpha.slope);
  require_finite("beta.b0", beta.intercept);
  require_finite("beta.b1", beta.slope);
  require_finite("alpha.a0_err", alpha.intercept_err);
  require_finite("alpha.a1_err", alpha.slope_err);
  require_finite("beta.b0_err", beta.intercept_err);
  require_finite("beta.b1_err", beta.slope_err);
  require_finite("exponents.delta_v", delta_v_exponent);
  require_finite("exponents.psi", psi_exponent);
  range.validate();
  cell.validate();
  // α, β are linear in C, so positive at both ends of the range means positive throughout it.
  for (double c : {range.cohesion_min, range.cohesion_max}) {
    if (!(alpha.at(c) > 0.0))
      throw std::invalid_argument("alpha(C = " + number(c) + ") = " + number(alpha.at(c)) +
                                  " is invalid; valid range: > 0 over the calibrated C range");
    if (!(beta.at(c) > 0.0))
      throw std::invalid_argument("beta(C = " + number(c) + ") = " + number(beta.at(c)) +
                                  " is invalid; valid range: > 0 over the calibrated C range");
  }
}

CalibratedDiffusivity::CalibratedDiffusivity(CalibratedLawParameters parameters)
    : parameters_(std::move(parameters)) {
  parameters_.validate();
}

bool CalibratedDiffusivity::inside_calibrated_range(const LocalFlowState& state) const {
  return parameters_.range.contains(state.inertial_number(), state.cohesion_number);
}

ClusterLawValues CalibratedDiffusivity::evaluate(const LocalFlowState& state) const {
  state.validate();
  const double inertial = state.inertial_number();
  if (!(inertial > 0.0))
    throw std::invalid_argument(
        "inertial number I = " + number(inertial) +
        " is invalid for the calibrated law; valid range: > 0 (the law diverges as I -> 0)");
  const double cohesion = state.cohesion_number;
  const double alpha = parameters_.alpha.at(cohesion);
  const double beta = parameters_.beta.at(cohesion);
  if (!(alpha > 0.0) || !(beta > 0.0))
    throw std::invalid_argument("cohesion number C = " + number(cohesion) +
                                " gives alpha = " + number(alpha) + ", beta = " + number(beta) +
                                "; valid range: C where both are > 0");
  const double d = state.grain_diameter;
  const double inertial_time = d * std::sqrt(state.density / state.pressure);  // t_i
  ClusterLawValues v;
  v.inertial_number = inertial;
  v.velocity_fluctuation =
      alpha * state.shear_rate * d * std::pow(inertial, -parameters_.delta_v_exponent);       // eq 8
  v.persistence_time = beta * inertial_time * std::pow(inertial, -parameters_.psi_exponent);  // eq 8
  v.cluster_size = v.velocity_fluctuation / state.shear_rate;                                 // eq 9
  v.cluster_lifetime = v.persistence_time;                                                    // eq 9
  v.diffusivity =
      eq10_diffusivity(d * d * state.shear_rate, alpha, beta, std::pow(inertial, diffusivity_exponent()));
  v.inside_calibrated_range = parameters_.range.contains(inertial, cohesion);
  return v;
}

double CalibratedDiffusivity::diffusivity(const LocalFlowState& state) const {
  return evaluate(state).diffusivity;
}

double CalibratedDiffusivity::diffusivity_at(double inertial_number, double cohesion_number) const {
  const double alpha = parameters_.alpha.at(cohesion_number);
  const double beta = parameters_.beta.at(cohesion_number);
  // Exactly the points evaluate() refuses go through it, for its messages.
  if (!(inertial_number > 0.0) || !std::isfinite(inertial_number) || !(cohesion_number >= 0.0) ||
      !std::isfinite(cohesion_number) || !(alpha > 0.0) || !(beta > 0.0)) {
    LocalFlowState state;
    state.shear_rate = inertial_number;
    state.cohesion_number = cohesion_number;
    return evaluate(state).diffusivity;
  }
  // d = 1, γ̇ = I: d²γ̇ = I exactly, so the value is bit for bit that of diffusivity().
  return eq10_diffusivity(inertial_number, alpha, beta, std::pow(inertial_number, diffusivity_exponent()));
}

std::string CalibratedDiffusivity::name() const {
  const auto& p = parameters_;
  std::ostringstream out;
  out.precision(4);
  auto signed_term = [](double v) {
    std::ostringstream t;
    t.precision(4);
    t << (v < 0 ? " - " : " + ") << std::abs(v);
    return t.str();
  };
  out << "calibrated D = d^2 gamma_dot alpha^2 beta I^(1-2a-b), alpha = " << p.alpha.intercept
      << signed_term(p.alpha.slope) << " C, beta = " << p.beta.intercept << signed_term(p.beta.slope)
      << " C, a = " << p.delta_v_exponent << ", b = " << p.psi_exponent << " (" << to_string(p.exponents)
      << "; " << p.cell.describe() << ")";
  return out.str();
}

CellSizeScaledDiffusivity::CellSizeScaledDiffusivity(std::unique_ptr<CalibratedDiffusivity> law,
                                                     double grains)
    : law_(std::move(law)), grains_(grains) {
  if (!law_->parameters().cell_size_law)
    throw std::invalid_argument(
        "the closure carries no cell_size_law, so it cannot be carried to another cell size; refit it with "
        "`granmix calibrate --fit-only DIR --cell-size-law data/cell_size_law.json`");
  if (!(grains_ > 0.0) || !std::isfinite(grains_))
    throw std::invalid_argument("cell grains = " + std::to_string(grains_) + " is invalid; valid range: > 0");
}

double CellSizeScaledDiffusivity::factor(double inertial_number, double cohesion_number) const {
  return cell_size_law().factor(inertial_number, cohesion_number, grains_, calibration_grains());
}

double CellSizeScaledDiffusivity::factor_err(double inertial_number, double cohesion_number) const {
  return cell_size_law().factor_err(inertial_number, cohesion_number, grains_, calibration_grains());
}

double CellSizeScaledDiffusivity::diffusivity(const LocalFlowState& state) const {
  return law_->diffusivity(state) * factor(state.inertial_number(), state.cohesion_number);
}

std::string CellSizeScaledDiffusivity::name() const {
  std::ostringstream out;
  out << law_->name() << " x F(I, C; N/" << law_->calibration_cell().grains_y << ") for N = " << grains_
      << " grains across (cell_size_law)";
  return out.str();
}

}  // namespace granmix::closure
