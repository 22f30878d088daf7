#include "closure/fits.hpp"

#include "common/number_format.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace granmix::closure {

namespace {

std::string number(double value) { return common::format_number(value, 10); }

std::string point_name(const char* what, std::size_t index, const Observation& p) {
  return std::string(what) + ": point " + std::to_string(index) + " (x = " + number(p.x) +
         ", y = " + number(p.y) + ", y_err = " + number(p.y_err) + ")";
}

void require_valid(const char* what, std::size_t index, const Observation& p, bool positive_y) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.y_err))
    throw std::invalid_argument(point_name(what, index, p) + " is not finite");
  if (!(p.y_err > 0.0)) throw std::invalid_argument(point_name(what, index, p) + " needs y_err > 0");
  if (positive_y && !(p.y > 0.0))
    throw std::invalid_argument(point_name(what, index, p) + " needs y > 0 for a log-log fit");
  if (positive_y && !(p.x > 0.0))
    throw std::invalid_argument(point_name(what, index, p) + " needs x > 0 for a log-log fit");
}

struct WeightedSolution {
  Eigen::VectorXd parameters;
  Eigen::MatrixXd covariance;  // already scaled by FitQuality::error_scale()²
  FitQuality quality;
};

// Minimises Σ ((y − Xβ)/σ)²; covariance (XᵀWX)⁻¹, W = diag(1/σ²), scaled when χ²/ν > 1.
WeightedSolution solve_weighted(const Eigen::MatrixXd& design, const Eigen::VectorXd& values,
                                const Eigen::VectorXd& errors, const char* what) {
  const Eigen::VectorXd weights_sqrt = errors.cwiseInverse();
  const Eigen::MatrixXd a = weights_sqrt.asDiagonal() * design;
  const Eigen::VectorXd b = weights_sqrt.cwiseProduct(values);
  const Eigen::MatrixXd normal = a.transpose() * a;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(normal);
  if (lu.rank() < design.cols())
    throw std::invalid_argument(std::string(what) +
                                ": the data do not determine every parameter (need more distinct x)");
  WeightedSolution out;
  out.parameters = lu.solve(a.transpose() * b);
  const Eigen::VectorXd residual = b - a * out.parameters;
  out.quality.chi_square = residual.squaredNorm();
  out.quality.degrees_of_freedom = static_cast<int>(design.rows() - design.cols());
  const double scale = out.quality.error_scale();
  out.covariance = lu.inverse() * (scale * scale);
  return out;
}

}  // namespace

double FitQuality::reduced_chi_square() const {
  if (degrees_of_freedom <= 0) return std::numeric_limits<double>::quiet_NaN();
  return chi_square / degrees_of_freedom;
}

double FitQuality::error_scale() const {
  if (degrees_of_freedom <= 0) return 1.0;
  return std::sqrt(std::max(1.0, reduced_chi_square()));
}

PowerLawFit fit_power_law(std::span<const Observation> points, std::optional<double> fixed_exponent) {
  constexpr const char* what = "power-law fit";
  if (points.empty()) throw std::invalid_argument(std::string(what) + ": no points");
  if (fixed_exponent && !std::isfinite(*fixed_exponent))
    throw std::invalid_argument(std::string(what) + ": fixed exponent is not finite");
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::VectorXd log_y(n), log_err(n);
  Eigen::MatrixXd design(n, fixed_exponent ? 1 : 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    require_valid(what, static_cast<std::size_t>(i), p, true);
    const double log_x = std::log(p.x);
    // log y = log A − a log x; with a fixed, log y + a log x = log A.
    log_y(i) = std::log(p.y) + (fixed_exponent ? *fixed_exponent * log_x : 0.0);
    log_err(i) = p.y_err / p.y;
    design(i, 0) = 1.0;
    if (!fixed_exponent) design(i, 1) = -log_x;
  }
  const auto solution = solve_weighted(design, log_y, log_err, what);
  PowerLawFit fit;
  fit.prefactor = std::exp(solution.parameters(0));
  fit.prefactor_err = fit.prefactor * std::sqrt(solution.covariance(0, 0));
  fit.exponent_fixed = fixed_exponent.has_value();
  fit.exponent = fixed_exponent ? *fixed_exponent : solution.parameters(1);
  fit.exponent_err = fixed_exponent ? 0.0 : std::sqrt(solution.covariance(1, 1));
  fit.quality = solution.quality;
  return fit;
}

LinearFit fit_line(std::span<const Observation> points) {
  constexpr const char* what = "linear fit";
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::VectorXd y(n), err(n);
  Eigen::MatrixXd design(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    require_valid(what, static_cast<std::size_t>(i), p, false);
    y(i) = p.y;
    err(i) = p.y_err;
    design(i, 0) = 1.0;
    design(i, 1) = p.x;
  }
  if (n < 2)
    throw std::invalid_argument(std::string(what) + ": needs at least 2 points with distinct x, got " +
                                std::to_string(n));
  const auto solution = solve_weighted(design, y, err, what);
  LinearFit fit;
  fit.intercept = solution.parameters(0);
  fit.slope = solution.parameters(1);
  fit.intercept_err = std::sqrt(solution.covariance(0, 0));
  fit.slope_err = std::sqrt(solution.covariance(1, 1));
  fit.covariance = solution.covariance(0, 1);
  fit.quality = solution.quality;
  return fit;
}

ConstantFit fit_constant(std::span<const Observation> points) {
  constexpr const char* what = "constant fit";
  if (points.empty()) throw std::invalid_argument(std::string(what) + ": no points");
  const auto n = static_cast<Eigen::Index>(points.size());
  Eigen::VectorXd y(n), err(n);
  Eigen::MatrixXd design = Eigen::MatrixXd::Ones(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    require_valid(what, static_cast<std::size_t>(i), p, false);
    y(i) = p.y;
    err(i) = p.y_err;
  }
  const auto solution = solve_weighted(design, y, err, what);
  return {solution.parameters(0), std::sqrt(solution.covariance(0, 0)), solution.quality};
}

SharedExponentFit fit_shared_exponent(const std::vector<std::vector<Observation>>& groups) {
  constexpr const char* what = "shared-exponent power-law fit";
  if (groups.empty()) throw std::invalid_argument(std::string(what) + ": no groups");
  Eigen::Index rows = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (groups[g].empty())
      throw std::invalid_argument(std::string(what) + ": group " + std::to_string(g) + " is empty");
    rows += static_cast<Eigen::Index>(groups[g].size());
  }
  const auto group_count = static_cast<Eigen::Index>(groups.size());
  // Columns: log prefactor of each group, then −log x (the common exponent).
  Eigen::MatrixXd design = Eigen::MatrixXd::Zero(rows, group_count + 1);
  Eigen::VectorXd log_y(rows), log_err(rows);
  Eigen::Index row = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (std::size_t i = 0; i < groups[g].size(); ++i, ++row) {
      const auto& p = groups[g][i];
      require_valid(what, static_cast<std::size_t>(row), p, true);
      design(row, static_cast<Eigen::Index>(g)) = 1.0;
      design(row, group_count) = -std::log(p.x);
      log_y(row) = std::log(p.y);
      log_err(row) = p.y_err / p.y;
    }
  }
  const auto solution = solve_weighted(design, log_y, log_err, what);
  SharedExponentFit fit;
  for (Eigen::Index g = 0; g < group_count; ++g) {
    const double prefactor = std::exp(solution.parameters(g));
    fit.prefactor.push_back(prefactor);
    fit.prefactor_err.push_back(prefactor * std::sqrt(solution.covariance(g, g)));
  }
  fit.exponent = solution.parameters(group_count);
  fit.exponent_err = std::sqrt(solution.covariance(group_count, group_count));
  fit.quality = solution.quality;
  return fit;
}

}  // namespace granmix::closure
