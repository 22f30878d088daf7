#include "closure/cell_size_law.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>

#include "common/number_format.hpp"

namespace granmix::closure {

namespace {

std::string number(double value) {
  return common::format_number(value, 10);
}

std::string valid_form_names() {
  std::string out;
  for (const auto& entry : cell_size_form_names) out += (out.empty() ? "" : ", ") + std::string(entry.name);
  return out;
}

void require_cell(double grains, const char* what) {
  if (!(grains > 0.0) || !std::isfinite(grains))
    throw std::invalid_argument(std::string(what) + " = " + number(grains) +
                                " grains is invalid; valid range: > 0");
}

struct LogFactor {
  double value = 0.0, err = 0.0;
};

LogFactor series_log_factor(const CellSizeSeries& s, double grains, double calibration_grains) {
  return {s.log_factor(grains, calibration_grains), s.log_factor_err(grains, calibration_grains)};
}

LogFactor blend(const LogFactor& a, const LogFactor& b, double t) {
  return {(1.0 - t) * a.value + t * b.value, (1.0 - t) * a.err + t * b.err};
}

// Where C falls among the series of one I (sorted by C): the one series at a measured C or beyond the
// ends (low == high), else the two that bracket it with the weight of the second (linear in C).
struct CohesionBracket {
  const CellSizeSeries* low = nullptr;
  const CellSizeSeries* high = nullptr;
  double weight = 0.0;
  bool within_range = false;  // C within the level's measured C
};

CohesionBracket bracket_cohesion(std::span<const CellSizeSeries> level, double cohesion_number) {
  const bool within_range =
      cohesion_number >= level.front().cohesion_number && cohesion_number <= level.back().cohesion_number;
  if (cohesion_number <= level.front().cohesion_number) return {&level.front(), &level.front(), 0.0, within_range};
  for (std::size_t k = 1; k < level.size(); ++k) {
    const auto& a = level[k - 1];
    const auto& b = level[k];
    if (cohesion_number == b.cohesion_number) return {&b, &b, 0.0, true};
    if (cohesion_number < b.cohesion_number)
      return {&a, &b, (cohesion_number - a.cohesion_number) / (b.cohesion_number - a.cohesion_number), true};
  }
  return {&level.back(), &level.back(), 0.0, within_range};
}

// The factor of one I level: linear in C between its series, held beyond the ends; at a measured C its
// series alone (so a neighbour's pole cannot refuse a cell that series covers).
LogFactor at_level(std::span<const CellSizeSeries> level, double cohesion_number, double grains,
                   double calibration_grains) {
  const CohesionBracket c = bracket_cohesion(level, cohesion_number);
  const LogFactor low = series_log_factor(*c.low, grains, calibration_grains);
  if (c.low == c.high) return low;
  return blend(low, series_log_factor(*c.high, grains, calibration_grains), c.weight);
}

// The series grouped by I (the law is sorted by I, then C).
std::vector<std::span<const CellSizeSeries>> levels_of(const std::vector<CellSizeSeries>& series) {
  std::vector<std::span<const CellSizeSeries>> levels;
  std::size_t begin = 0;
  for (std::size_t k = 1; k <= series.size(); ++k)
    if (k == series.size() || series[k].inertial_number != series[begin].inertial_number) {
      levels.emplace_back(series.data() + begin, k - begin);
      begin = k;
    }
  return levels;
}

// The one or two I levels that bracket I, with the weight of the second (linear in ln I).
struct Bracket {
  std::span<const CellSizeSeries> low, high;
  double weight = 0.0;
};

Bracket bracket(const std::vector<CellSizeSeries>& series, double inertial_number) {
  if (!(inertial_number > 0.0) || !std::isfinite(inertial_number))
    throw std::invalid_argument("I = " + number(inertial_number) + " is invalid; valid range: > 0");
  const auto levels = levels_of(series);
  if (inertial_number <= levels.front().front().inertial_number) return {levels.front(), levels.front(), 0.0};
  for (std::size_t k = 1; k < levels.size(); ++k) {
    const double high = levels[k].front().inertial_number;
    if (inertial_number == high) return {levels[k], levels[k], 0.0};  // a measured I: its series alone
    if (inertial_number < high) {
      const double low = levels[k - 1].front().inertial_number;
      return {levels[k - 1], levels[k], std::log(inertial_number / low) / std::log(high / low)};
    }
  }
  return {levels.back(), levels.back(), 0.0};
}

LogFactor interpolated(const std::vector<CellSizeSeries>& series, double inertial_number,
                       double cohesion_number, double grains, double calibration_grains) {
  require_cell(grains, "cell");
  require_cell(calibration_grains, "calibration cell");
  const Bracket b = bracket(series, inertial_number);
  return blend(at_level(b.low, cohesion_number, grains, calibration_grains),
               at_level(b.high, cohesion_number, grains, calibration_grains), b.weight);
}

// Within the C of the level, and N within the cells of the series the factor at C is made of (the one at
// C, or the two bracketing it), not of every series at that I.
bool level_covers(std::span<const CellSizeSeries> level, double cohesion_number, double grains) {
  const CohesionBracket c = bracket_cohesion(level, cohesion_number);
  auto within = [grains](const CellSizeSeries& s) {
    return grains >= s.grains_min && grains <= s.grains_max;
  };
  return c.within_range && within(*c.low) && within(*c.high);
}

}  // namespace

std::string_view to_string(CellSizeForm form) {
  for (const auto& entry : cell_size_form_names)
    if (entry.form == form) return entry.name;
  return "unknown";
}

CellSizeForm parse_cell_size_form(std::string_view name) {
  for (const auto& entry : cell_size_form_names)
    if (entry.name == name) return entry.form;
  throw std::invalid_argument("cell-size law form = " + std::string(name) +
                              " is invalid; valid values: " + valid_form_names());
}

namespace {

// The saturating law's u = (ξ/N)^q and the derivatives of ln(1 + u) in ξ and q.
struct SaturatingTerm {
  double log_value = 0.0, d_shape = 0.0, d_exponent = 0.0;
};

SaturatingTerm saturating_term(double scale, double exponent, double grains) {
  const double u = std::pow(scale / grains, exponent);
  const double weight = u / (1.0 + u);
  return {std::log1p(u), weight * exponent / scale, weight * std::log(scale / grains)};
}

}  // namespace

double CellSizeSeries::log_factor(double grains, double calibration_grains) const {
  switch (form) {
    case CellSizeForm::power:
      return shape * std::log(grains / calibration_grains);
    case CellSizeForm::saturating:
      // D = D_∞/(1 + (ξ/N)^q): the ratio of the two cells' denominators.
      return saturating_term(shape, exponent, calibration_grains).log_value -
             saturating_term(shape, exponent, grains).log_value;
    case CellSizeForm::converging:
      break;
  }
  // converging: D ∝ 1 + r/N, finite only above the pole N = −r.
  const double at_cell = 1.0 + shape / grains, at_calibration = 1.0 + shape / calibration_grains;
  if (!(at_cell > 0.0) || !(at_calibration > 0.0))
    throw std::invalid_argument("cell of " + number(!(at_cell > 0.0) ? grains : calibration_grains) +
                                " grains is invalid for the converging cell-size law D ∝ 1 + r/N with r = " +
                                number(shape) + "; valid range: N > " + number(-shape));
  return std::log(at_cell / at_calibration);
}

double CellSizeSeries::log_factor_err(double grains, double calibration_grains) const {
  switch (form) {
    case CellSizeForm::power:
      return std::abs(std::log(grains / calibration_grains)) * shape_err;
    case CellSizeForm::saturating: {
      // Linear propagation with the (ξ, q) covariance: σ² = g_ξ² σ_ξ² + g_q² σ_q² + 2 ρ g_ξ g_q σ_ξ σ_q.
      const SaturatingTerm cal = saturating_term(shape, exponent, calibration_grains);
      const SaturatingTerm cell = saturating_term(shape, exponent, grains);
      const double by_shape = (cal.d_shape - cell.d_shape) * shape_err;
      const double by_exponent = (cal.d_exponent - cell.d_exponent) * exponent_err;
      return std::sqrt(std::max(0.0, by_shape * by_shape + by_exponent * by_exponent +
                                         2.0 * shape_exponent_correlation * by_shape * by_exponent));
    }
    case CellSizeForm::converging:
      break;
  }
  // d/dr ln[(1 + r/N)/(1 + r/N_cal)] = 1/(N + r) − 1/(N_cal + r).
  return std::abs(1.0 / (grains + shape) - 1.0 / (calibration_grains + shape)) * shape_err;
}

void CellSizeLaw::validate() const {
  if (series.empty())
    throw std::invalid_argument("cell_size_law.series is empty; valid: at least one series");
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const std::string key = "cell_size_law.series[" + std::to_string(k) + "]";
    if (!std::isfinite(s.inertial_number) || !(s.inertial_number > 0.0))
      throw std::invalid_argument(key + ".I = " + number(s.inertial_number) +
                                  " is invalid; valid range: > 0");
    if (!std::isfinite(s.cohesion_number) || s.cohesion_number < 0.0)
      throw std::invalid_argument(key + ".C = " + number(s.cohesion_number) +
                                  " is invalid; valid range: >= 0");
    if (!std::isfinite(s.shape) || (s.form == CellSizeForm::power && std::abs(s.shape) > 2.0) ||
        (s.form == CellSizeForm::saturating && !(s.shape > 0.0)))
      throw std::invalid_argument(key + ".shape = " + number(s.shape) + " is invalid; valid range: " +
                                  (s.form == CellSizeForm::power        ? "p in [-2, 2]"
                                   : s.form == CellSizeForm::saturating ? "xi > 0 grains"
                                                                        : "finite r"));
    if (!std::isfinite(s.shape_err) || s.shape_err < 0.0)
      throw std::invalid_argument(key + ".shape_err = " + number(s.shape_err) +
                                  " is invalid; valid range: >= 0");
    if (!(s.grains_min > 0.0) || !(s.grains_max >= s.grains_min) || !std::isfinite(s.grains_max))
      throw std::invalid_argument(key + ".grains = [" + number(s.grains_min) + ", " + number(s.grains_max) +
                                  "] is invalid; valid: 0 < grains_min <= grains_max");
    if (s.form == CellSizeForm::saturating) {
      if (!(s.exponent > 0.0) || !(s.exponent <= 4.0))
        throw std::invalid_argument(key + ".exponent = " + number(s.exponent) +
                                    " is invalid; valid range: q in (0, 4]");
      if (!std::isfinite(s.exponent_err) || s.exponent_err < 0.0)
        throw std::invalid_argument(key + ".exponent_err = " + number(s.exponent_err) +
                                    " is invalid; valid range: >= 0");
      if (!(std::abs(s.shape_exponent_correlation) <= 1.0))
        throw std::invalid_argument(key + ".correlation = " + number(s.shape_exponent_correlation) +
                                    " is invalid; valid range: [-1, 1]");
    }
    if (s.form == CellSizeForm::converging && !(s.grains_min + s.shape > 0.0))
      throw std::invalid_argument(key + ".shape = " + number(s.shape) +
                                  " is invalid; valid: the pole N = -r below the smallest cell " +
                                  number(s.grains_min));
    if (k > 0) {
      const auto& previous = series[k - 1];
      if (s.inertial_number < previous.inertial_number ||
          (s.inertial_number == previous.inertial_number && !(s.cohesion_number > previous.cohesion_number)))
        throw std::invalid_argument(key + " (I = " + number(s.inertial_number) +
                                    ", C = " + number(s.cohesion_number) +
                                    ") is invalid; valid: series sorted by I then C, each (I, C) once");
    }
  }
}

double CellSizeLaw::factor(double inertial_number, double cohesion_number, double grains,
                           double calibration_grains) const {
  return std::exp(interpolated(series, inertial_number, cohesion_number, grains, calibration_grains).value);
}

double CellSizeLaw::factor_err(double inertial_number, double cohesion_number, double grains,
                               double calibration_grains) const {
  const LogFactor f = interpolated(series, inertial_number, cohesion_number, grains, calibration_grains);
  return std::exp(f.value) * f.err;
}

bool CellSizeLaw::covers(double inertial_number, double cohesion_number, double grains) const {
  if (inertial_number < series.front().inertial_number || inertial_number > series.back().inertial_number)
    return false;
  const Bracket b = bracket(series, inertial_number);
  return level_covers(b.low, cohesion_number, grains) && level_covers(b.high, cohesion_number, grains);
}

namespace {

std::string describe_levels(const std::vector<std::span<const CellSizeSeries>>& levels) {
  std::string out;
  for (const auto& level : levels) {
    out += (out.empty() ? "I = " : "; I = ") + number(level.front().inertial_number) + ":";
    for (std::size_t k = 0; k < level.size(); ++k) {
      const auto& s = level[k];
      const char* shape_name = s.form == CellSizeForm::power        ? " p = "
                               : s.form == CellSizeForm::saturating ? " xi = "
                                                                    : " r = ";
      out += std::string(k ? "," : "") + " C = " + number(s.cohesion_number) + " " +
             std::string(to_string(s.form)) + shape_name + common::format_number(s.shape, 3) + " ± " +
             common::format_number(s.shape_err, 2);
      if (s.form == CellSizeForm::saturating)
        out += ", q = " + common::format_number(s.exponent, 3) + " ± " +
               common::format_number(s.exponent_err, 2);
      out += " (" + number(s.grains_min) + ".." + number(s.grains_max) + " grains)";
    }
  }
  return out;
}

}  // namespace

std::string CellSizeLaw::describe() const {
  return describe_levels(levels_of(series));
}

std::string CellSizeLaw::describe_at(double inertial_number) const {
  const Bracket b = bracket(series, inertial_number);
  if (b.low.data() == b.high.data()) return describe_levels({b.low});
  return describe_levels({b.low, b.high});
}

}  // namespace granmix::closure
