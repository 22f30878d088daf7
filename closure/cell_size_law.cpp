#include "closure/cell_size_law.hpp"

#include <cmath>
#include <stdexcept>

#include "common/number_format.hpp"

namespace granmix::closure {

namespace {

std::string number(double value) {
  return common::format_number(value, 10);
}

// Linear interpolation of member `value` of the levels at C, constant beyond the ends.
template <class Member>
double interpolated(const std::vector<CellSizeExponent>& levels, double cohesion_number, Member value) {
  if (cohesion_number <= levels.front().cohesion_number) return levels.front().*value;
  if (cohesion_number >= levels.back().cohesion_number) return levels.back().*value;
  for (std::size_t k = 1; k < levels.size(); ++k)
    if (cohesion_number <= levels[k].cohesion_number) {
      const auto& a = levels[k - 1];
      const auto& b = levels[k];
      const double t = (cohesion_number - a.cohesion_number) / (b.cohesion_number - a.cohesion_number);
      return (1.0 - t) * a.*value + t * b.*value;
    }
  return levels.back().*value;
}

}  // namespace

void CellSizeLaw::validate() const {
  if (exponents.empty())
    throw std::invalid_argument("cell_size_law.exponents is empty; valid: at least one level");
  for (std::size_t k = 0; k < exponents.size(); ++k) {
    const auto& e = exponents[k];
    const std::string key = "cell_size_law.exponents[" + std::to_string(k) + "]";
    if (!std::isfinite(e.exponent) || std::abs(e.exponent) > 2.0)
      throw std::invalid_argument(key + ".p = " + number(e.exponent) + " is invalid; valid range: [-2, 2]");
    if (!std::isfinite(e.exponent_err) || e.exponent_err < 0.0)
      throw std::invalid_argument(key + ".p_err = " + number(e.exponent_err) +
                                  " is invalid; valid range: >= 0");
    if (!std::isfinite(e.cohesion_number) || e.cohesion_number < 0.0)
      throw std::invalid_argument(key + ".C = " + number(e.cohesion_number) +
                                  " is invalid; valid range: >= 0");
    if (!std::isfinite(e.inertial_number) || !(e.inertial_number > 0.0))
      throw std::invalid_argument(key + ".I = " + number(e.inertial_number) +
                                  " is invalid; valid range: > 0");
    if (k > 0 && !(e.cohesion_number > exponents[k - 1].cohesion_number))
      throw std::invalid_argument(key + ".C = " + number(e.cohesion_number) +
                                  " is invalid; valid: levels sorted by C, each C once");
  }
  if (!(grains_min > 0.0) || !(grains_max >= grains_min) || !std::isfinite(grains_max))
    throw std::invalid_argument("cell_size_law.grains = [" + number(grains_min) + ", " + number(grains_max) +
                                "] is invalid; valid: 0 < grains_min <= grains_max");
}

double CellSizeLaw::exponent_at(double cohesion_number) const {
  return interpolated(exponents, cohesion_number, &CellSizeExponent::exponent);
}

double CellSizeLaw::exponent_err_at(double cohesion_number) const {
  return interpolated(exponents, cohesion_number, &CellSizeExponent::exponent_err);
}

double CellSizeLaw::factor(double cohesion_number, double grains_ratio) const {
  if (!(grains_ratio > 0.0) || !std::isfinite(grains_ratio))
    throw std::invalid_argument("cell size ratio = " + number(grains_ratio) +
                                " is invalid; valid range: > 0");
  return std::pow(grains_ratio, exponent_at(cohesion_number));
}

double CellSizeLaw::factor_err(double cohesion_number, double grains_ratio) const {
  return factor(cohesion_number, grains_ratio) * std::abs(std::log(grains_ratio)) *
         exponent_err_at(cohesion_number);
}

bool CellSizeLaw::covers(double cohesion_number, double grains) const {
  return cohesion_number >= exponents.front().cohesion_number &&
         cohesion_number <= exponents.back().cohesion_number && grains >= grains_min && grains <= grains_max;
}

}  // namespace granmix::closure
