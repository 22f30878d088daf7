#include "closure/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/number_format.hpp"

namespace granmix::closure {

namespace {

std::string number(double value) {
  return common::format_number(value, 10);
}

void require_positive_measurement(const CaseMeasurement& c, const char* key, double value) {
  if (!std::isfinite(value) || !(value > 0.0))
    throw std::invalid_argument("case " + c.name + ": " + key + " = " + number(value) +
                                " is invalid; valid range: finite, > 0");
}

void validate_case(const CaseMeasurement& c) {
  require_positive_measurement(c, "inertial_number", c.inertial_number);
  if (!std::isfinite(c.cohesion_number) || c.cohesion_number < 0.0)
    throw std::invalid_argument("case " + c.name + ": cohesion_number = " + number(c.cohesion_number) +
                                " is invalid; valid range: >= 0");
  require_positive_measurement(c, "diffusion.delta_v", c.delta_v);
  require_positive_measurement(c, "diffusion.delta_v_err", c.delta_v_err);
  require_positive_measurement(c, "diffusion.psi", c.psi);
  require_positive_measurement(c, "diffusion.psi_err", c.psi_err);
  require_positive_measurement(c, "diffusion.D_einstein", c.d_einstein);
  require_positive_measurement(c, "diffusion.D_einstein_err", c.d_einstein_err);
  require_positive_measurement(c, "box.Ly", c.length_y);
  require_positive_measurement(c, "rheology.mu", c.friction);
  require_positive_measurement(c, "rheology.mu_err", c.friction_err);
  require_positive_measurement(c, "rheology.phi", c.packing_fraction);
  require_positive_measurement(c, "rheology.phi_err", c.packing_fraction_err);
}

// The fits that the bootstrap repeats on every resample.
struct CoreFits {
  std::vector<CohesionLevelFit> per_cohesion;
  LinearFit alpha, beta, alpha_free, beta_free;
  SharedExponentFit delta_v_shared, psi_shared;
  ConstantFit bagnold;
};

// groups: cases per cohesion level, levels sorted by C.
CoreFits fit_all(const std::vector<double>& levels,
                 const std::vector<std::vector<const CaseMeasurement*>>& groups) {
  CoreFits out;
  std::vector<Observation> alpha_points, beta_points, bagnold_points;
  std::vector<std::vector<Observation>> delta_v_groups, psi_groups;
  for (std::size_t g = 0; g < levels.size(); ++g) {
    std::vector<Observation> delta_v, psi;
    for (const auto* c : groups[g]) {
      delta_v.push_back({c->inertial_number, c->delta_v, c->delta_v_err});
      psi.push_back({c->inertial_number, c->psi, c->psi_err});
      bagnold_points.push_back({c->inertial_number, c->d_einstein, c->d_einstein_err});
    }
    CohesionLevelFit level;
    level.cohesion_number = levels[g];
    level.cases = static_cast<int>(groups[g].size());
    level.delta_v_fixed = fit_power_law(delta_v, CalibratedLawParameters::paper_delta_v_exponent);
    level.psi_fixed = fit_power_law(psi, CalibratedLawParameters::paper_psi_exponent);
    std::vector<double> distinct;
    for (const auto& p : delta_v) distinct.push_back(p.x);
    std::sort(distinct.begin(), distinct.end());
    if (std::unique(distinct.begin(), distinct.end()) - distinct.begin() >= 2) {
      level.delta_v_free = fit_power_law(delta_v);
      level.psi_free = fit_power_law(psi);
    }
    alpha_points.push_back({levels[g], level.delta_v_fixed.prefactor, level.delta_v_fixed.prefactor_err});
    beta_points.push_back({levels[g], level.psi_fixed.prefactor, level.psi_fixed.prefactor_err});
    out.per_cohesion.push_back(level);
    delta_v_groups.push_back(std::move(delta_v));
    psi_groups.push_back(std::move(psi));
  }
  out.alpha = fit_line(alpha_points);
  out.beta = fit_line(beta_points);
  out.delta_v_shared = fit_shared_exponent(delta_v_groups);
  out.psi_shared = fit_shared_exponent(psi_groups);
  std::vector<Observation> alpha_free_points, beta_free_points;
  for (std::size_t g = 0; g < levels.size(); ++g) {
    alpha_free_points.push_back(
        {levels[g], out.delta_v_shared.prefactor[g], out.delta_v_shared.prefactor_err[g]});
    beta_free_points.push_back({levels[g], out.psi_shared.prefactor[g], out.psi_shared.prefactor_err[g]});
  }
  out.alpha_free = fit_line(alpha_free_points);
  out.beta_free = fit_line(beta_free_points);
  out.bagnold = fit_constant(bagnold_points);
  return out;
}

// Percentile interval of `values` at the given two-sided confidence (linear interpolation).
Interval percentile_interval(std::vector<double> values, double confidence) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  auto quantile = [&](double q) {
    const double position = q * static_cast<double>(values.size() - 1);
    const auto below = static_cast<std::size_t>(std::floor(position));
    const auto above = std::min(below + 1, values.size() - 1);
    const double weight = position - static_cast<double>(below);
    return values[below] * (1.0 - weight) + values[above] * weight;
  };
  const double tail = 0.5 * (1.0 - confidence);
  return {quantile(tail), quantile(1.0 - tail)};
}

}  // namespace

void CalibrationOptions::validate() const {
  if (bootstrap_resamples < 0)
    throw std::invalid_argument("bootstrap_resamples = " + std::to_string(bootstrap_resamples) +
                                " is invalid; valid range: >= 0");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("confidence = " + number(confidence) + " is invalid; valid range: (0, 1)");
}

namespace {

// χ² of the cases' D_einstein/(γ̇d²) against a law's D/(γ̇d²) at their (I, C).
template <class Law>
FitQuality diffusivity_misfit(const std::vector<CaseMeasurement>& cases, int fitted_coefficients, Law&& law) {
  FitQuality q;
  for (const auto& c : cases) {
    const double residual = (law(c.inertial_number, c.cohesion_number) - c.d_einstein) / c.d_einstein_err;
    q.chi_square += residual * residual;
  }
  q.degrees_of_freedom = static_cast<int>(cases.size()) - fitted_coefficients;
  return q;
}

LawSelection select_law(const Calibration& c) {
  auto cluster_law = [](const CalibratedLawParameters& p) {
    return [p](double inertial_number, double cohesion_number) {
      // eq 10 in units of γ̇d²: α²β I^(1−2a−b)
      return eq10_diffusivity(1.0, p.alpha.at(cohesion_number), p.beta.at(cohesion_number),
                              std::pow(inertial_number, 1.0 - 2.0 * p.delta_v_exponent - p.psi_exponent));
    };
  };
  constexpr int paper_coefficients = 4, free_coefficients = 6, bagnold_coefficients = 1;
  LawSelection s;
  s.paper = diffusivity_misfit(c.cases, paper_coefficients, cluster_law(c.law(ExponentChoice::paper_fixed)));
  s.free = diffusivity_misfit(c.cases, free_coefficients, cluster_law(c.law(ExponentChoice::fitted_free)));
  s.bagnold =
      diffusivity_misfit(c.cases, bagnold_coefficients, [&](double, double) { return c.bagnold.value; });
  // Lowest χ²/ν; a law with ν ≤ 0 (as many coefficients as cases) cannot be judged and is not preferred.
  double best = std::numeric_limits<double>::infinity();
  for (const auto& entry : diffusivity_law_names) {
    const FitQuality& q = s.quality(entry.kind);
    if (q.degrees_of_freedom > 0 && q.reduced_chi_square() < best) {
      best = q.reduced_chi_square();
      s.preferred = entry.kind;
    }
  }
  return s;
}

}  // namespace

std::string to_string(DiffusivityLawKind kind) {
  for (const auto& entry : diffusivity_law_names)
    if (entry.kind == kind) return entry.name;
  throw std::logic_error("unnamed diffusivity law");
}

const FitQuality& LawSelection::quality(DiffusivityLawKind kind) const {
  switch (kind) {
    case DiffusivityLawKind::paper_exponents:
      return paper;
    case DiffusivityLawKind::free_exponents:
      return free;
    case DiffusivityLawKind::bagnold:
      return bagnold;
  }
  throw std::logic_error("unhandled diffusivity law");
}

CalibratedLawParameters Calibration::law(ExponentChoice choice) const {
  CalibratedLawParameters p;
  p.exponents = choice;
  const bool fixed = choice == ExponentChoice::paper_fixed;
  const LinearFit& a = fixed ? alpha : alpha_free;
  const LinearFit& b = fixed ? beta : beta_free;
  p.alpha = {a.intercept, a.intercept_err, a.slope, a.slope_err};
  p.beta = {b.intercept, b.intercept_err, b.slope, b.slope_err};
  p.delta_v_exponent = fixed ? CalibratedLawParameters::paper_delta_v_exponent : delta_v_shared.exponent;
  p.psi_exponent = fixed ? CalibratedLawParameters::paper_psi_exponent : psi_shared.exponent;
  p.range = range;
  p.cell = cell;
  p.cell_size_law = cell_size_law;
  return p;
}

Calibration calibrate(std::vector<CaseMeasurement> cases, const CalibrationOptions& options) {
  options.validate();
  if (cases.empty()) throw std::invalid_argument("calibration: no finished cases to fit");
  for (const auto& c : cases) validate_case(c);
  for (const auto& c : cases)
    if (c.grains_x != cases.front().grains_x || c.grains_y != cases.front().grains_y)
      throw std::invalid_argument(
          "case " + c.name + " has " + std::to_string(c.grains_x) + "x" + std::to_string(c.grains_y) +
          " grains but case " + cases.front().name + " has " + std::to_string(cases.front().grains_x) + "x" +
          std::to_string(cases.front().grains_y) + "; one calibration uses one cell size");
  std::sort(cases.begin(), cases.end(), [](const auto& l, const auto& r) {
    return std::pair(l.cohesion_number, l.inertial_number) < std::pair(r.cohesion_number, r.inertial_number);
  });

  std::map<double, std::vector<const CaseMeasurement*>> by_cohesion;
  for (const auto& c : cases) by_cohesion[c.cohesion_number].push_back(&c);
  if (by_cohesion.size() < 2)
    throw std::invalid_argument("calibration: α(C) and β(C) need at least 2 distinct cohesion numbers, got " +
                                std::to_string(by_cohesion.size()));
  std::vector<double> levels;
  std::vector<std::vector<const CaseMeasurement*>> groups;
  for (const auto& [level, members] : by_cohesion) {
    levels.push_back(level);
    groups.push_back(members);
  }

  const CoreFits core = fit_all(levels, groups);
  Calibration out;
  out.options = options;
  out.per_cohesion = core.per_cohesion;
  out.alpha = core.alpha;
  out.beta = core.beta;
  out.alpha_free = core.alpha_free;
  out.beta_free = core.beta_free;
  out.delta_v_shared = core.delta_v_shared;
  out.psi_shared = core.psi_shared;
  out.bagnold = core.bagnold;

  out.range.inertial_min = out.range.inertial_max = cases.front().inertial_number;
  out.range.cohesion_min = levels.front();
  out.range.cohesion_max = levels.back();
  out.cell.grains_x = cases.front().grains_x;
  out.cell.grains_y = cases.front().grains_y;
  out.cell.length_y_min = out.cell.length_y_max = cases.front().length_y;
  for (const auto& c : cases) {
    out.range.inertial_min = std::min(out.range.inertial_min, c.inertial_number);
    out.range.inertial_max = std::max(out.range.inertial_max, c.inertial_number);
    out.cell.length_y_min = std::min(out.cell.length_y_min, c.length_y);
    out.cell.length_y_max = std::max(out.cell.length_y_max, c.length_y);
  }

  // Bootstrap over cases: resample each cohesion level's cases with replacement (each level keeps its
  // count, so every level stays in the α(C), β(C) fits), refit, and take percentile intervals.
  std::mt19937_64 generator(options.bootstrap_seed);
  std::vector<double> a0, a1, b0, b1, ea, eb, a0f, a1f, b0f, b1f, bag;
  // A resample is degenerate when it drew one distinct I at some level; allow that many redraws per
  // accepted resample before giving up (a sweep that needs more cannot be bootstrapped meaningfully).
  constexpr int max_draws_per_resample = 20;
  int draws = 0;
  while (static_cast<int>(a0.size()) < options.bootstrap_resamples &&
         draws < max_draws_per_resample * options.bootstrap_resamples) {
    ++draws;
    std::vector<std::vector<const CaseMeasurement*>> resampled(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
      std::uniform_int_distribution<std::size_t> pick(0, groups[g].size() - 1);
      for (std::size_t k = 0; k < groups[g].size(); ++k) resampled[g].push_back(groups[g][pick(generator)]);
    }
    CoreFits fits;
    try {
      fits = fit_all(levels, resampled);
    } catch (const std::invalid_argument&) {
      ++out.bootstrap.rejected;
      continue;
    }
    a0.push_back(fits.alpha.intercept);
    a1.push_back(fits.alpha.slope);
    b0.push_back(fits.beta.intercept);
    b1.push_back(fits.beta.slope);
    ea.push_back(fits.delta_v_shared.exponent);
    eb.push_back(fits.psi_shared.exponent);
    a0f.push_back(fits.alpha_free.intercept);
    a1f.push_back(fits.alpha_free.slope);
    b0f.push_back(fits.beta_free.intercept);
    b1f.push_back(fits.beta_free.slope);
    bag.push_back(fits.bagnold.value);
  }
  auto& boot = out.bootstrap;
  boot.resamples = static_cast<int>(a0.size());
  const double conf = options.confidence;
  boot.alpha0 = percentile_interval(a0, conf);
  boot.alpha1 = percentile_interval(a1, conf);
  boot.beta0 = percentile_interval(b0, conf);
  boot.beta1 = percentile_interval(b1, conf);
  boot.delta_v_exponent = percentile_interval(ea, conf);
  boot.psi_exponent = percentile_interval(eb, conf);
  boot.alpha0_free = percentile_interval(a0f, conf);
  boot.alpha1_free = percentile_interval(a1f, conf);
  boot.beta0_free = percentile_interval(b0f, conf);
  boot.beta1_free = percentile_interval(b1f, conf);
  boot.bagnold_b = percentile_interval(bag, conf);
  std::vector<RheologyObservation> rheology_points;
  for (const auto& c : cases)
    rheology_points.push_back({c.inertial_number, c.cohesion_number, c.friction, c.friction_err,
                               c.packing_fraction, c.packing_fraction_err});
  try {
    out.rheology = fit_rheology(rheology_points, out.range);
  } catch (const std::invalid_argument& e) {
    out.rheology_note = e.what();
  }
  out.cases = std::move(cases);
  out.law_selection = select_law(out);
  return out;
}

}  // namespace granmix::closure
