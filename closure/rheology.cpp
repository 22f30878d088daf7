#include "closure/rheology.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "common/number_format.hpp"

namespace granmix::closure {

namespace {

std::string number(double value) { return common::format_number(value, 10); }

// Levenberg–Marquardt controls (as common/mixing.cpp): damping ×/÷ 10 on rejected/accepted steps.
constexpr int max_iterations = 500;
constexpr double initial_damping = 1e-3;
constexpr double damping_factor = 10.0;
constexpr double relative_step_tolerance = 1e-12;
// Starting point of the μ(I) fit: μ_s just below the smallest measured μ, μ_2 well above the largest,
// I_0 = 0.3 (frictional discs: Jop et al. quote I_0 ≈ 0.28 for glass beads), no C dependence.
constexpr double start_static_margin = 0.02;
constexpr double start_limit_margin = 0.3;
constexpr double start_inertial_scale = 0.3;

struct FrictionModel {
  // p = μ_s0, μ_s1, μ_20, μ_21, I_00, I_01.
  static double value(const Eigen::VectorXd& p, double i, double c, Eigen::Matrix<double, 1, 6>& gradient) {
    const double s = p[0] + p[1] * c, l = p[2] + p[3] * c, z = p[4] + p[5] * c;
    const double w = i / (i + z);
    const double d_s = 1.0 - w, d_l = w, d_z = -(l - s) * i / ((i + z) * (i + z));
    gradient << d_s, c * d_s, d_l, c * d_l, d_z, c * d_z;
    return s + (l - s) * w;
  }
};

FitQuality quality_of(double chi_square, int points, int parameters) {
  FitQuality q;
  q.chi_square = chi_square;
  q.degrees_of_freedom = points - parameters;
  return q;
}

LinearInCohesion coefficient(const Eigen::VectorXd& p, const Eigen::MatrixXd& covariance, int first) {
  return {p[first], std::sqrt(covariance(first, first)), p[first + 1], std::sqrt(covariance(first + 1, first + 1))};
}

}  // namespace

double RheologyLaw::friction(double inertial_number, double cohesion_number) const {
  const double s = friction_static.at(cohesion_number), l = friction_limit.at(cohesion_number);
  return s + (l - s) / (1.0 + inertial_scale.at(cohesion_number) / inertial_number);
}

double RheologyLaw::packing_fraction(double inertial_number, double cohesion_number) const {
  return packing_dense.at(cohesion_number) - packing_slope.at(cohesion_number) * inertial_number;
}

std::optional<double> RheologyLaw::inertial_number(double mu, double cohesion_number) const {
  const double s = friction_static.at(cohesion_number), l = friction_limit.at(cohesion_number);
  if (!(mu > s) || !(mu < l)) return std::nullopt;
  return inertial_scale.at(cohesion_number) * (mu - s) / (l - mu);
}

void RheologyLaw::validate() const {
  for (const auto& [key, c] : {std::pair{"rheology.mu_s", &friction_static}, std::pair{"rheology.mu_2", &friction_limit},
                               std::pair{"rheology.I0", &inertial_scale}, std::pair{"rheology.phi_0", &packing_dense},
                               std::pair{"rheology.phi_1", &packing_slope}})
    for (double v : {c->intercept, c->slope, c->intercept_err, c->slope_err})
      if (!std::isfinite(v)) throw std::invalid_argument(std::string(key) + " has a non-finite coefficient");
  range.validate();
  for (double c : {range.cohesion_min, range.cohesion_max}) {
    if (!(friction_limit.at(c) > friction_static.at(c)))
      throw std::invalid_argument("rheology: mu_2(C = " + number(c) + ") = " + number(friction_limit.at(c)) +
                                  " is invalid; valid range: > mu_s = " + number(friction_static.at(c)));
    if (!(inertial_scale.at(c) > 0.0))
      throw std::invalid_argument("rheology: I0(C = " + number(c) + ") = " + number(inertial_scale.at(c)) +
                                  " is invalid; valid range: > 0");
    if (!(packing_dense.at(c) > 0.0 && packing_dense.at(c) < 1.0))
      throw std::invalid_argument("rheology: phi_0(C = " + number(c) + ") = " + number(packing_dense.at(c)) +
                                  " is invalid; valid range: (0, 1)");
  }
}

RheologyFit fit_rheology(std::span<const RheologyObservation> cases, const CalibrationRange& range) {
  std::set<double> cohesion_levels, inertial_numbers;
  for (const auto& c : cases) {
    for (double v : {c.inertial_number, c.friction, c.friction_err, c.packing_fraction, c.packing_fraction_err})
      if (!std::isfinite(v) || !(v > 0.0))
        throw std::invalid_argument("rheology fit: a case at I = " + number(c.inertial_number) + ", C = " +
                                    number(c.cohesion_number) + " has a non-positive or non-finite mu or phi");
    cohesion_levels.insert(c.cohesion_number);
    inertial_numbers.insert(c.inertial_number);
  }
  if (cohesion_levels.size() < 2 || inertial_numbers.size() < 3 || cases.size() < 7)
    throw std::invalid_argument("rheology fit: needs at least 7 cases, 2 distinct C and 3 distinct I; got " +
                                std::to_string(cases.size()) + " cases, " + std::to_string(cohesion_levels.size()) +
                                " C, " + std::to_string(inertial_numbers.size()) + " I");
  const auto n = static_cast<Eigen::Index>(cases.size());
  RheologyFit out;

  // μ(I, C): Levenberg–Marquardt on the weighted residuals.
  double mu_min = cases.front().friction, mu_max = mu_min;
  for (const auto& c : cases) {
    mu_min = std::min(mu_min, c.friction);
    mu_max = std::max(mu_max, c.friction);
  }
  Eigen::VectorXd p(6);
  p << mu_min - start_static_margin, 0.0, mu_max + start_limit_margin, 0.0, start_inertial_scale, 0.0;
  Eigen::MatrixXd jacobian(n, 6);
  Eigen::VectorXd residual(n);
  auto evaluate = [&](const Eigen::VectorXd& q, Eigen::MatrixXd& j, Eigen::VectorXd& r) {
    Eigen::Matrix<double, 1, 6> gradient;
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto& c = cases[static_cast<std::size_t>(k)];
      const double value = FrictionModel::value(q, c.inertial_number, c.cohesion_number, gradient);
      r[k] = (value - c.friction) / c.friction_err;
      j.row(k) = gradient / c.friction_err;
    }
    return r.squaredNorm();
  };
  double cost = evaluate(p, jacobian, residual);
  double damping = initial_damping;
  Eigen::MatrixXd trial_jacobian(n, 6);
  Eigen::VectorXd trial_residual(n);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * residual;
    bool accepted = false;
    double relative_step = 0.0;
    while (!accepted && damping < 1e12) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += damping * normal.diagonal().cwiseMax(1e-300);
      const Eigen::VectorXd step = -damped.ldlt().solve(gradient);
      const Eigen::VectorXd trial = p + step;
      const double trial_cost = evaluate(trial, trial_jacobian, trial_residual);
      if (std::isfinite(trial_cost) && trial_cost <= cost) {
        relative_step = (step.array().abs() / (p.array().abs() + 1e-3)).maxCoeff();
        p = trial;
        cost = trial_cost;
        jacobian = trial_jacobian;
        residual = trial_residual;
        damping = std::max(damping / damping_factor, 1e-12);
        accepted = true;
      } else {
        damping *= damping_factor;
      }
    }
    if (!accepted || relative_step < relative_step_tolerance) break;
  }
  out.friction_quality = quality_of(cost, static_cast<int>(n), 6);
  const Eigen::MatrixXd friction_covariance = (jacobian.transpose() * jacobian).inverse() *
                                              std::pow(out.friction_quality.error_scale(), 2);

  // φ(I, C) = φ_00 + φ_01 C − (φ_10 + φ_11 C) I: weighted linear least squares.
  Eigen::MatrixXd design(n, 4);
  Eigen::VectorXd target(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& c = cases[static_cast<std::size_t>(k)];
    const double w = 1.0 / c.packing_fraction_err;
    design.row(k) << w, w * c.cohesion_number, -w * c.inertial_number, -w * c.inertial_number * c.cohesion_number;
    target[k] = w * c.packing_fraction;
  }
  const Eigen::MatrixXd packing_normal = design.transpose() * design;
  const Eigen::VectorXd packing = packing_normal.ldlt().solve(design.transpose() * target);
  out.packing_quality = quality_of((design * packing - target).squaredNorm(), static_cast<int>(n), 4);
  const Eigen::MatrixXd packing_covariance = packing_normal.inverse() * std::pow(out.packing_quality.error_scale(), 2);

  out.law.friction_static = coefficient(p, friction_covariance, 0);
  out.law.friction_limit = coefficient(p, friction_covariance, 2);
  out.law.inertial_scale = coefficient(p, friction_covariance, 4);
  out.law.packing_dense = coefficient(packing, packing_covariance, 0);
  out.law.packing_slope = coefficient(packing, packing_covariance, 2);
  out.law.range = range;
  out.law.validate();
  return out;
}

}  // namespace granmix::closure
