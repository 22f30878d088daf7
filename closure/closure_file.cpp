#include "closure/closure_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "common/json_reader.hpp"
#include "common/output_dir.hpp"
#include "common/shear_summary.hpp"
#include "common/version.hpp"

namespace granmix::closure {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// NaN (e.g. χ²/ν of an exactly determined fit) is written as null.
json finite_or_null(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

json interval_json(const Interval& interval, int resamples) {
  if (resamples == 0) return nullptr;
  return json::array({interval.low, interval.high});
}

json power_law_json(const PowerLawFit& fit, const char* prefactor_key, const char* exponent_key) {
  json out;
  out[prefactor_key] = fit.prefactor;
  out[std::string(prefactor_key) + "_err"] = fit.prefactor_err;
  out[exponent_key] = fit.exponent;
  out[std::string(exponent_key) + "_err"] = fit.exponent_err;
  out["reduced_chi2"] = finite_or_null(fit.quality.reduced_chi_square());
  return out;
}

json line_json(const LinearFit& fit, const char* intercept_key, const char* slope_key,
               const Interval& intercept_ci, const Interval& slope_ci, int resamples) {
  const std::string i(intercept_key), s(slope_key);
  return {{i, fit.intercept},
          {i + "_err", fit.intercept_err},
          {s, fit.slope},
          {s + "_err", fit.slope_err},
          {i + "_ci", interval_json(intercept_ci, resamples)},
          {s + "_ci", interval_json(slope_ci, resamples)},
          {"covariance", fit.covariance},
          {"reduced_chi2", finite_or_null(fit.quality.reduced_chi_square())}};
}

// ---- reading ----------------------------------------------------------------------------------

using Reader = common::JsonReader;

json parse_file(const fs::path& path) {
  return common::parse_json_file(path);
}

json cell_size_law_json(const CellSizeLaw& law) {
  json series = json::array();
  for (const auto& s : law.series) {
    json entry = {{"I", s.inertial_number},        {"C", s.cohesion_number},
                  {"law", to_string(s.form)},      {"shape", s.shape},
                  {"shape_err", s.shape_err},      {"grains", {s.grains_min, s.grains_max}},
                  {"chi2_per_dof", s.chi2_per_dof}};
    if (s.form == CellSizeForm::saturating) {
      entry["exponent"] = s.exponent;
      entry["exponent_err"] = s.exponent_err;
      entry["correlation"] = s.shape_exponent_correlation;
    }
    series.push_back(std::move(entry));
  }
  return {{"form", cell_size_law_form},
          {"series", series},
          {"source", law.source}};
}

std::pair<double, double> read_grains_range(const Reader& r, const json& node, const std::string& key) {
  if (!node.is_array() || node.size() != 2 || !node[0].is_number() || !node[1].is_number())
    r.fail(key, "must be [min, max], grains across");
  return {node[0].get<double>(), node[1].get<double>()};
}

// The law as written before it depended on I (one power-law exponent per C at a single I, one range
// of cells for all): read as power-law series, so closures written then still carry it.
std::vector<CellSizeSeries> read_legacy_exponents(const Reader& r, const json& block) {
  const json& levels = r.child(block, "cell_size_law", "exponents");
  if (!levels.is_array()) r.fail("cell_size_law.exponents", "must be an array");
  const auto [grains_min, grains_max] =
      read_grains_range(r, r.child(block, "cell_size_law", "grains"), "cell_size_law.grains");
  std::vector<CellSizeSeries> series;
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const std::string key = "cell_size_law.exponents[" + std::to_string(k) + "]";
    series.push_back({r.finite(levels[k], key, "I"), r.finite(levels[k], key, "C"), CellSizeForm::power,
                      r.finite(levels[k], key, "p"), r.finite(levels[k], key, "p_err"), grains_min,
                      grains_max, 0.0});
  }
  return series;
}

CellSizeLaw read_cell_size_law(const Reader& r, const json& block) {
  CellSizeLaw law;
  if (block.is_object() && !block.contains("series") && block.contains("exponents")) {
    law.series = read_legacy_exponents(r, block);
  } else {
    const json& series = r.child(block, "cell_size_law", "series");
    if (!series.is_array()) r.fail("cell_size_law.series", "must be an array");
    for (std::size_t k = 0; k < series.size(); ++k) {
      const std::string key = "cell_size_law.series[" + std::to_string(k) + "]";
      CellSizeSeries s;
      s.inertial_number = r.finite(series[k], key, "I");
      s.cohesion_number = r.finite(series[k], key, "C");
      const json& form = r.child(series[k], key, "law");
      try {
        s.form = parse_cell_size_form(form.is_string() ? form.get<std::string>() : form.dump());
      } catch (const std::invalid_argument& e) {
        r.fail(key + ".law", e.what());
      }
      s.shape = r.finite(series[k], key, "shape");
      s.shape_err = r.finite(series[k], key, "shape_err");
      std::tie(s.grains_min, s.grains_max) =
          read_grains_range(r, r.child(series[k], key, "grains"), key + ".grains");
      if (series[k].contains("chi2_per_dof")) s.chi2_per_dof = r.finite(series[k], key, "chi2_per_dof");
      if (s.form == CellSizeForm::saturating) {
        s.exponent = r.finite(series[k], key, "exponent");
        s.exponent_err = r.finite(series[k], key, "exponent_err");
        s.shape_exponent_correlation = r.finite(series[k], key, "correlation");
      }
      law.series.push_back(s);
    }
  }
  const json& source = r.child(block, "cell_size_law", "source");
  law.source = source.is_string() ? source.get<std::string>() : source.dump();
  try {
    law.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.file.string() + ": " + e.what());
  }
  return law;
}

LinearInCohesion read_line(const Reader& r, const json& node, const std::string& parent,
                           const char* intercept_key, const char* slope_key) {
  const json& block = r.child(node, "", parent);
  const std::string i(intercept_key), s(slope_key);
  return {r.finite(block, parent, i), r.finite(block, parent, i + "_err"), r.finite(block, parent, s),
          r.finite(block, parent, s + "_err")};
}

CalibratedLawParameters read_calibrated(const Reader& r, const json& doc, ExponentChoice choice) {
  CalibratedLawParameters p;
  p.exponents = choice;
  const json& exponents = r.child(doc, "", "exponents");
  if (choice == ExponentChoice::paper_fixed) {
    p.alpha = read_line(r, doc, "alpha", "a0", "a1");
    p.beta = read_line(r, doc, "beta", "b0", "b1");
  } else {
    const Reader nested{r.file};
    p.alpha = read_line(nested, exponents, "alpha", "a0", "a1");
    p.beta = read_line(nested, exponents, "beta", "b0", "b1");
    p.delta_v_exponent = r.finite(exponents, "exponents", "delta_v");
    p.psi_exponent = r.finite(exponents, "exponents", "psi");
  }
  const json& range = r.child(doc, "", "range");
  p.range = {r.finite(range, "range", "I_min"), r.finite(range, "range", "I_max"),
             r.finite(range, "range", "C_min"), r.finite(range, "range", "C_max")};
  const json& cell = r.child(doc, "", "calibration_cell");
  p.cell = {r.integer(cell, "calibration_cell", "grains_x"), r.integer(cell, "calibration_cell", "grains_y"),
            r.finite(cell, "calibration_cell", "Ly_min"), r.finite(cell, "calibration_cell", "Ly_max")};
  if (doc.contains("cell_size_law") && !doc.at("cell_size_law").is_null())
    p.cell_size_law = read_cell_size_law(r, doc.at("cell_size_law"));
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(r.file.string() + ": " + e.what());
  }
  return p;
}

}  // namespace

namespace {

struct ClosureLawChoiceName {
  ClosureLawChoice choice;
  const char* name;
  const char* description;
};
constexpr ClosureLawChoiceName closure_law_choice_names[] = {
    {ClosureLawChoice::best, "best", "the law closure.json records as fitting its cases' D best"},
    {ClosureLawChoice::calibrated_paper_exponents, diffusivity_law_names[0].name,
     diffusivity_law_names[0].description},
    {ClosureLawChoice::calibrated_free_exponents, diffusivity_law_names[1].name,
     diffusivity_law_names[1].description},
    {ClosureLawChoice::fitted_bagnold, diffusivity_law_names[2].name, diffusivity_law_names[2].description},
};

ClosureLawChoice closure_law_choice_of(DiffusivityLawKind kind) {
  switch (kind) {
    case DiffusivityLawKind::paper_exponents:
      return ClosureLawChoice::calibrated_paper_exponents;
    case DiffusivityLawKind::free_exponents:
      return ClosureLawChoice::calibrated_free_exponents;
    case DiffusivityLawKind::bagnold:
      return ClosureLawChoice::fitted_bagnold;
  }
  throw std::logic_error("unhandled diffusivity law");
}

}  // namespace

ClosureLawChoice closure_law_choice_from_string(const std::string& text) {
  std::string valid;
  for (const auto& entry : closure_law_choice_names) {
    if (text == entry.name) return entry.choice;
    valid += (valid.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw std::invalid_argument("closure law = '" + text + "' is invalid; valid: " + valid);
}

std::string to_string(ClosureLawChoice choice) {
  for (const auto& entry : closure_law_choice_names)
    if (entry.choice == choice) return entry.name;
  throw std::logic_error("unnamed closure law choice");
}

std::string closure_law_choice_help() {
  std::string out;
  for (const auto& entry : closure_law_choice_names)
    out += (out.empty() ? "" : "; ") + std::string(entry.name) + ": " + entry.description;
  return out;
}

std::string closure_json_text(const Calibration& c, const std::vector<std::string>& missing_cases) {
  const int n = c.bootstrap.resamples;
  const auto& boot = c.bootstrap;
  json doc;
  doc["alpha"] = line_json(c.alpha, "a0", "a1", boot.alpha0, boot.alpha1, n);
  doc["beta"] = line_json(c.beta, "b0", "b1", boot.beta0, boot.beta1, n);
  doc["exponents"] = {{"delta_v", c.delta_v_shared.exponent},
                      {"delta_v_err", c.delta_v_shared.exponent_err},
                      {"delta_v_ci", interval_json(boot.delta_v_exponent, n)},
                      {"delta_v_reduced_chi2", finite_or_null(c.delta_v_shared.quality.reduced_chi_square())},
                      {"psi", c.psi_shared.exponent},
                      {"psi_err", c.psi_shared.exponent_err},
                      {"psi_ci", interval_json(boot.psi_exponent, n)},
                      {"psi_reduced_chi2", finite_or_null(c.psi_shared.quality.reduced_chi_square())},
                      {"alpha", line_json(c.alpha_free, "a0", "a1", boot.alpha0_free, boot.alpha1_free, n)},
                      {"beta", line_json(c.beta_free, "b0", "b1", boot.beta0_free, boot.beta1_free, n)}};
  doc["bagnold_b"] = {{"b", c.bagnold.value},
                      {"b_err", c.bagnold.value_err},
                      {"b_ci", interval_json(boot.bagnold_b, n)},
                      {"reduced_chi2", finite_or_null(c.bagnold.quality.reduced_chi_square())}};
  {
    const auto& selection = c.law_selection;
    json laws = json::object();
    for (const auto& entry : diffusivity_law_names) {
      const FitQuality& q = selection.quality(entry.kind);
      laws[entry.name] = {{"chi2", q.chi_square},
                          {"dof", q.degrees_of_freedom},
                          {"reduced_chi2", finite_or_null(q.reduced_chi_square())}};
    }
    doc["law_selection"] = {
        {"preferred", to_string(selection.preferred)},
        {"laws", laws},
        {"criterion",
         "lowest chi2/dof of the cases' D_einstein against each law at their (I, C), with the measured "
         "errors; dof = cases - fitted coefficients (paper 4, free 6, bagnold 1); the default law of "
         "every command (--closure-law best)"}};
  }
  if (c.cell_size_law) doc["cell_size_law"] = cell_size_law_json(*c.cell_size_law);
  // The paper's own fits (closure/paper_law.hpp), for figures and readers that compare with them.
  doc["paper"] = {{"alpha", {{"a0", paper::alpha0}, {"a1", paper::alpha1}}},
                  {"beta", {{"b0", paper::beta0}, {"b1", paper::beta1}}},
                  {"exponents", {{"delta_v", paper::delta_v_exponent}, {"psi", paper::psi_exponent}}},
                  {"source", "Macaulay & Rognon, eqs 8 and 10"}};
  json levels = json::array();
  for (std::size_t g = 0; g < c.per_cohesion.size(); ++g) {
    const auto& level = c.per_cohesion[g];
    json entry = {{"C", level.cohesion_number},
                  {"cases", level.cases},
                  {"fixed",
                   {{"delta_v", power_law_json(level.delta_v_fixed, "alpha", "a")},
                    {"psi", power_law_json(level.psi_fixed, "beta", "b")}}},
                  {"free", nullptr},
                  {"shared_exponents",
                   {{"alpha", c.delta_v_shared.prefactor[g]},
                    {"alpha_err", c.delta_v_shared.prefactor_err[g]},
                    {"beta", c.psi_shared.prefactor[g]},
                    {"beta_err", c.psi_shared.prefactor_err[g]}}}};
    if (level.delta_v_free && level.psi_free)
      entry["free"] = {{"delta_v", power_law_json(*level.delta_v_free, "alpha", "a")},
                       {"psi", power_law_json(*level.psi_free, "beta", "b")}};
    levels.push_back(entry);
  }
  doc["per_cohesion"] = levels;
  if (c.rheology) {
    const auto& law = c.rheology->law;
    auto coefficient = [](const LinearInCohesion& k) {
      return json{{"c0", k.intercept}, {"c0_err", k.intercept_err}, {"c1", k.slope}, {"c1_err", k.slope_err}};
    };
    doc["rheology"] = {
        {"friction",
         {{"form", "mu(I, C) = mu_s + (mu_2 - mu_s) / (1 + I0 / I), each coefficient c0 + c1 C"},
          {"mu_s", coefficient(law.friction_static)},
          {"mu_2", coefficient(law.friction_limit)},
          {"I0", coefficient(law.inertial_scale)},
          {"reduced_chi2", finite_or_null(c.rheology->friction_quality.reduced_chi_square())}}},
        {"packing_fraction",
         {{"form", "phi(I, C) = phi_0 - phi_1 I, each coefficient c0 + c1 C"},
          {"phi_0", coefficient(law.packing_dense)},
          {"phi_1", coefficient(law.packing_slope)},
          {"reduced_chi2", finite_or_null(c.rheology->packing_quality.reduced_chi_square())}}},
        {"note",
         "steady homogeneous shear of the calibration cases; errors scaled by sqrt(reduced chi2) when > 1"}};
  } else {
    doc["rheology"] = nullptr;
    doc["rheology_note"] = c.rheology_note;
  }
  doc["range"] = {{"I_min", c.range.inertial_min},
                  {"I_max", c.range.inertial_max},
                  {"C_min", c.range.cohesion_min},
                  {"C_max", c.range.cohesion_max}};
  doc["calibration_cell"] = {
      {"grains_x", c.cell.grains_x},
      {"grains_y", c.cell.grains_y},
      {"Ly_min", c.cell.length_y_min},
      {"Ly_max", c.cell.length_y_max},
      {"note", c.cell_size_law ? "in 2D the measured Psi and D depend on the cell size: D holds in "
                                 "cells of this size; for a square cell of N grains across, carry "
                                 "it by cell_size_law (granmix closure eval / mix --cell-grains N, "
                                 "Python cell_grains=N; docs/finite-size.md)"
                               : "in 2D the measured Psi and D depend on the cell size: apply this "
                                 "closure to cells of this size or state the extrapolation (it "
                                 "carries no cell_size_law)"}};
  json cases = json::array();
  for (const auto& m : c.cases)
    cases.push_back({{"name", m.name},
                     {"I", m.inertial_number},
                     {"C", m.cohesion_number},
                     {"grains", std::to_string(m.grains_x) + "x" + std::to_string(m.grains_y)},
                     {"strain", m.measure_strain},
                     {"transient_strain", m.transient_strain},
                     {"seed", m.seed},
                     {"Ly", m.length_y},
                     {"delta_v", m.delta_v},
                     {"delta_v_err", m.delta_v_err},
                     {"psi", m.psi},
                     {"psi_err", m.psi_err},
                     {"D_einstein", m.d_einstein},
                     {"D_einstein_err", m.d_einstein_err},
                     {"D_green_kubo", m.d_green_kubo},
                     {"D_green_kubo_err", m.d_green_kubo_err},
                     {"mu", m.friction},
                     {"mu_err", m.friction_err},
                     {"phi", m.packing_fraction},
                     {"phi_err", m.packing_fraction_err}});
  doc["cases"] = cases;
  doc["fit"] = {{"method",
                 "weighted least squares in log-log; errors from the covariance, scaled by "
                 "sqrt(reduced chi2) when it exceeds 1; *_ci are bootstrap percentile intervals "
                 "over cases resampled within each C"},
                {"bootstrap_resamples", boot.resamples},
                {"bootstrap_rejected", boot.rejected},
                {"bootstrap_seed", c.options.bootstrap_seed},
                {"confidence", c.options.confidence},
                {"missing_cases", missing_cases},
                {"units", "delta_v in gamma_dot d, psi in t_i, D in gamma_dot d^2"},
                {"version", granmix::version_string}};
  return doc.dump(2) + "\n";
}

CalibratedLawParameters load_calibrated_law(const fs::path& path, ExponentChoice choice) {
  const json doc = parse_file(path);
  return read_calibrated(Reader{path}, doc, choice);
}

RheologyLaw load_rheology(const fs::path& path) {
  const json doc = parse_file(path);
  const Reader r{path};
  if (!doc.is_object() || !doc.contains("rheology") || doc.at("rheology").is_null())
    throw std::invalid_argument(path.string() +
                                " has no rheology (mu(I, C), phi(I, C)), which the predictive "
                                "path needs; refit the calibration with: granmix calibrate --fit-only DIR");
  const json& block = doc.at("rheology");
  auto line = [&](const char* group, const char* key) {
    const json& g = r.child(block, "rheology", group);
    const std::string parent = std::string("rheology.") + group + "." + key;
    const json& k = r.child(g, std::string("rheology.") + group, key);
    return LinearInCohesion{r.finite(k, parent, "c0"), r.finite(k, parent, "c0_err"),
                            r.finite(k, parent, "c1"), r.finite(k, parent, "c1_err")};
  };
  RheologyLaw law;
  law.friction_static = line("friction", "mu_s");
  law.friction_limit = line("friction", "mu_2");
  law.inertial_scale = line("friction", "I0");
  law.packing_dense = line("packing_fraction", "phi_0");
  law.packing_slope = line("packing_fraction", "phi_1");
  const json& range = r.child(doc, "", "range");
  law.range = {r.finite(range, "range", "I_min"), r.finite(range, "range", "I_max"),
               r.finite(range, "range", "C_min"), r.finite(range, "range", "C_max")};
  try {
    law.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
  return law;
}

namespace {

// `best` replaced by the law the file's law_selection.preferred names; any other choice unchanged.
ClosureLawChoice resolved_choice(const Reader& r, const json& doc, ClosureLawChoice choice) {
  if (choice != ClosureLawChoice::best) return choice;
  std::string valid;
  for (const auto& entry : diffusivity_law_names)
    valid += (valid.empty() ? "" : ", ") + std::string(entry.name);
  if (!doc.contains("law_selection"))
    r.fail("law_selection",
           "is missing (the file predates granmix recording which law fits best): refit with `granmix "
           "calibrate --fit-only SWEEP_DIR`, or choose the law: " +
               valid);
  const json& preferred = r.child(r.child(doc, "", "law_selection"), "law_selection", "preferred");
  const std::string name = preferred.is_string() ? preferred.get<std::string>() : preferred.dump();
  for (const auto& entry : diffusivity_law_names)
    if (name == entry.name) return closure_law_choice_of(entry.kind);
  r.fail("law_selection.preferred", "= " + name + " is invalid; valid: " + valid);
}

}  // namespace

CellSizeLaw load_cell_size_law(const fs::path& path) {
  const json doc = parse_file(path);
  const Reader r{path};
  return read_cell_size_law(r, r.child(doc, "", "cell_size_law"));
}

ClosureLawChoice resolve_closure_law_choice(const fs::path& path, ClosureLawChoice choice) {
  if (choice != ClosureLawChoice::best) return choice;
  const json doc = parse_file(path);
  if (doc.is_object() && doc.contains("law")) return choice;  // a hand-written law has no choice to make
  return resolved_choice(Reader{path}, doc, choice);
}

std::unique_ptr<DiffusivityLaw> load_closure(const fs::path& path, ClosureLawChoice choice) {
  const json doc = parse_file(path);
  const Reader r{path};
  if (!doc.is_object()) throw std::invalid_argument(path.string() + ": a closure file must be a JSON object");
  auto wrap = [&](auto&& make) -> std::unique_ptr<DiffusivityLaw> {
    try {
      return make();
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      if (what.rfind(path.string(), 0) == 0) throw;
      throw std::invalid_argument(path.string() + ": " + what);
    }
  };
  if (doc.contains("law")) {  // a hand-written comparison law
    const json& law = doc.at("law");
    const std::string kind = law.is_string() ? law.get<std::string>() : law.dump();
    if (kind == "constant")
      return wrap([&] { return std::make_unique<ConstantDiffusivity>(r.finite(doc, "", "D")); });
    if (kind == "bagnold")
      return wrap([&] { return std::make_unique<BagnoldDiffusivity>(r.finite(doc, "", "b")); });
    r.fail("law",
           "= " + kind +
               " is invalid; valid: constant, bagnold (or no 'law' key for a calibration's closure.json)");
  }
  choice = resolved_choice(r, doc, choice);
  switch (choice) {
    case ClosureLawChoice::best:
      break;  // resolved above
    case ClosureLawChoice::calibrated_paper_exponents:
      return std::make_unique<CalibratedDiffusivity>(read_calibrated(r, doc, ExponentChoice::paper_fixed));
    case ClosureLawChoice::calibrated_free_exponents:
      return std::make_unique<CalibratedDiffusivity>(read_calibrated(r, doc, ExponentChoice::fitted_free));
    case ClosureLawChoice::fitted_bagnold: {
      const json& block = r.child(doc, "", "bagnold_b");
      return wrap([&] { return std::make_unique<BagnoldDiffusivity>(r.finite(block, "bagnold_b", "b")); });
    }
  }
  throw std::logic_error("unhandled closure law choice");
}

CaseMeasurement read_case_summary(const fs::path& summary_json, const std::string& case_name) {
  const auto s = common::read_shear_summary(summary_json);
  CaseMeasurement m;
  m.name = case_name;
  m.inertial_number = s.inertial_number;
  m.cohesion_number = s.cohesion_number;
  m.grains_x = s.grains_x;
  m.grains_y = s.grains_y;
  m.measure_strain = s.measure_strain;
  m.transient_strain = s.transient_strain;
  m.seed = s.seed;
  m.length_y = s.length_y;
  m.delta_v = s.delta_v;
  m.delta_v_err = s.delta_v_err;
  m.psi = s.psi;
  m.psi_err = s.psi_err;
  m.d_einstein = s.d_einstein;
  m.d_einstein_err = s.d_einstein_err;
  m.d_green_kubo = s.d_green_kubo;
  m.d_green_kubo_err = s.d_green_kubo_err;
  m.friction = s.friction;
  m.friction_err = s.friction_err;
  m.packing_fraction = s.packing_fraction;
  m.packing_fraction_err = s.packing_fraction_err;
  return m;
}

}  // namespace granmix::closure
