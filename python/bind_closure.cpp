// granmix.Closure: a diffusivity law from a closure file (or a comparison law built in Python),
// evaluated on numpy arrays with ufunc broadcasting. Units: d = ρ = P = 1, so t_i = 1 and γ̇ = I;
// D in d²/t_i, δv in d/t_i, Ψ in t_i (DESIGN.md §1–2, closure/calibrated_law.hpp).
#include <fmt/core.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "closure/calibrated_law.hpp"
#include "closure/closure_file.hpp"
#include "closure/diffusivity_law.hpp"
#include "closure/paper_law.hpp"
#include "closure/rheology.hpp"
#include "common/output_dir.hpp"
#include "python/bindings.hpp"
#include "python/closure_arrays.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace granmix::python {

namespace {

// A law plus what the file said about it. Immutable once built, shared by every Python reference.
struct Closure {
  std::shared_ptr<const closure::DiffusivityLaw> law;
  // The cluster law (laws "paper" and "free") or null; only it has δv, Ψ and range warnings, as in the CLI.
  const closure::CalibratedDiffusivity* cluster_law = nullptr;
  std::string path;        // empty for a law built in Python
  std::string law_choice;  // "paper" | "free" | "bagnold" (calibration file, `best` resolved) or "constant" |
                           // "bagnold"
  // The calibration's coefficients, range and cell when the file is a calibration's closure.json
  // (also for its fitted Bagnold law, whose b was fitted over the same runs).
  std::optional<closure::CalibratedLawParameters> calibration;
  // The rheology μ(I, C), φ(I, C) of a calibration that fitted it (closure.json "rheology"), else empty.
  std::optional<closure::RheologyLaw> rheology;
};

// The CLI's check in `granmix closure eval` (apps/cmd_closure.cpp), with its message.
void require_positive_inertial_number(double inertial_number) {
  if (!(inertial_number > 0.0))
    throw std::invalid_argument(fmt::format("-I = {} is invalid; valid range: > 0", inertial_number));
}

// The warning `granmix closure eval` prints (apps/cmd_closure.cpp), for the first point outside the
// range; with more than one point evaluated it adds how many were outside.
std::string range_warning(const closure::CalibrationRange& r, double inertial, double cohesion,
                          std::size_t outside, std::size_t total) {
  std::string text = fmt::format(
      "(I, C) = ({:g}, {:g}) is outside the calibrated range I in [{:g}, {:g}], C in [{:g}, {:g}]; "
      "the values are an extrapolation",
      inertial, cohesion, r.inertial_min, r.inertial_max, r.cohesion_min, r.cohesion_max);
  if (total > 1) text += fmt::format(" ({} of {} points outside)", outside, total);
  return text;
}

// Below this many points the GIL is kept: releasing it costs more than the loop.
constexpr std::size_t gil_release_points = 4096;

closure::LocalFlowState state_at(double inertial_number, double cohesion_number) {
  closure::LocalFlowState state;  // d = ρ = P = 1: γ̇ = I
  state.shear_rate = inertial_number;
  state.cohesion_number = cohesion_number;
  return state;
}

// Evaluates value(I, C) over the broadcast of I and C like a numpy ufunc (a float for two scalars),
// then issues one ClosureRangeWarning if any point was outside the calibrated range.
template <class Value>
py::object evaluate(const Closure& c, const py::object& inertial, const py::object& cohesion, Value value) {
  std::size_t total = 0, outside = 0;
  double first_inertial = 0.0, first_cohesion = 0.0;
  const closure::CalibrationRange* range = c.cluster_law ? &c.cluster_law->calibration_range() : nullptr;
  auto at_point = [&](double i, double k) -> double {
    require_positive_inertial_number(i);
    ++total;
    if (range != nullptr && !range->contains(i, k)) {
      if (outside == 0) first_inertial = i, first_cohesion = k;
      ++outside;
    }
    return value(i, k);
  };
  py::object result = py::vectorize(at_point)(inertial, cohesion);
  if (outside > 0)
    warn(closure_range_warning(), range_warning(*range, first_inertial, first_cohesion, outside, total));
  return result;
}

// D of the cluster law over the broadcast of I and C: the vectorised eq 10 with its checks and the range
// count in one pass (closure_arrays.cpp), then the CLI's message for the first refused point if any.
// py::vectorize would call the law once per point with a scalar pow, three times slower than numpy's
// vectorised pow on the same formula.
py::object cluster_diffusivity(const Closure& c, const py::object& inertial_object,
                               const py::object& cohesion_object) {
  const auto& law = *c.cluster_law;
  const auto& range = law.calibration_range();
  const auto is_number = [](const py::object& o) { return PyFloat_Check(o.ptr()) || PyLong_Check(o.ptr()); };
  if (is_number(inertial_object) && is_number(cohesion_object)) {  // two Python numbers: no numpy round trip
    const double i = inertial_object.cast<double>(), co = cohesion_object.cast<double>();
    double out = 0.0;
    if (calibrated_diffusivity(law, &i, true, &co, true, &out, 1).any_refused) {
      require_positive_inertial_number(i);
      law.diffusivity_at(i, co);
    }
    if (!range.contains(i, co)) warn(closure_range_warning(), range_warning(range, i, co, 1, 1));
    return py::float_(out);
  }
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const auto numpy = py::module_::import("numpy");
  Array inertial = Array::ensure(inertial_object), cohesion = Array::ensure(cohesion_object);
  if (!inertial || !cohesion) throw py::type_error("I and C must be numbers or array-likes of numbers");
  const py::tuple shape = numpy.attr("broadcast_shapes")(inertial.attr("shape"), cohesion.attr("shape"));
  std::vector<py::ssize_t> extents;
  std::size_t n = 1;
  for (const auto extent : shape) {
    extents.push_back(extent.cast<py::ssize_t>());
    n *= static_cast<std::size_t>(extents.back());
  }
  // One value stands for every point; an array of another shape than the result is broadcast into one.
  const auto prepare = [&](Array& a) {
    if (a.size() == 1) return true;
    if (static_cast<std::size_t>(a.size()) != n)
      a = Array::ensure(numpy.attr("ascontiguousarray")(numpy.attr("broadcast_to")(a, shape)));
    return false;
  };
  const bool one_inertial = prepare(inertial), one_cohesion = prepare(cohesion);
  const double* i_data = inertial.data();
  const double* c_data = cohesion.data();
  const auto point = [&](std::size_t k) {
    return std::pair{one_inertial ? i_data[0] : i_data[k], one_cohesion ? c_data[0] : c_data[k]};
  };
  Array out(extents);
  PointsCheck check;
  {
    std::optional<py::gil_scoped_release> release;
    if (n >= gil_release_points) release.emplace();
    check = calibrated_diffusivity(law, i_data, one_inertial, c_data, one_cohesion, out.mutable_data(), n);
  }
  if (check.any_refused)
    for (std::size_t k = 0; k < n; ++k) {  // the first refused point, with the CLI's message or the law's
      const auto [i, co] = point(k);
      require_positive_inertial_number(i);
      law.diffusivity_at(i, co);
    }
  if (check.outside_range > 0)
    for (std::size_t k = 0; k < n; ++k)
      if (const auto [i, co] = point(k); !range.contains(i, co)) {
        warn(closure_range_warning(), range_warning(range, i, co, check.outside_range, n));
        break;
      }
  if (extents.empty()) return py::float_(out.data()[0]);
  return out;
}

const closure::CalibratedDiffusivity& require_cluster_law(const Closure& c, const char* quantity) {
  if (c.cluster_law == nullptr)
    throw std::invalid_argument(
        fmt::format("{}{} needs a calibrated cluster law (law 'paper' or 'free'); this closure is {}",
                    c.path.empty() ? "" : c.path + ": ", quantity, c.law->name()));
  return *c.cluster_law;
}

std::shared_ptr<Closure> load(const std::filesystem::path& path, const std::optional<std::string>& law) {
  // The CLI's default (--closure-law best), resolved to the law the file records as fitting best.
  const auto choice = closure::resolve_closure_law_choice(
      path, law ? closure::closure_law_choice_from_string(*law) : closure::default_closure_law_choice);
  const std::string choice_text = closure::to_string(choice);
  auto c = std::make_shared<Closure>();
  c->law = closure::load_closure(path, choice);
  // load_closure has already parsed the file, so this parse succeeds.
  const auto doc = nlohmann::json::parse(common::read_text_file(path));
  const bool hand_written = doc.is_object() && doc.contains("law");
  c->path = path.string();
  c->cluster_law = dynamic_cast<const closure::CalibratedDiffusivity*>(c->law.get());
  if (c->cluster_law != nullptr) {
    c->law_choice = choice_text;
    c->calibration = c->cluster_law->parameters();
  } else if (hand_written) {
    c->law_choice = dynamic_cast<const closure::ConstantDiffusivity*>(c->law.get()) ? "constant" : "bagnold";
  } else {
    c->law_choice = choice_text;  // a calibration's fitted Bagnold law: keep its calibration's range and cell
    c->calibration = closure::load_calibrated_law(path, closure::ExponentChoice::paper_fixed);
  }
  if (doc.is_object() && doc.contains("rheology") && !doc.at("rheology").is_null())
    c->rheology = closure::load_rheology(path);
  return c;
}

const closure::RheologyLaw& require_rheology(const Closure& c, const char* quantity) {
  if (!c.rheology)
    throw std::invalid_argument(
        fmt::format("{}{} needs the rheology mu(I, C), phi(I, C), which this closure does not carry; refit "
                    "the calibration "
                    "with: granmix calibrate --fit-only DIR",
                    c.path.empty() ? "" : c.path + ": ", quantity));
  return *c.rheology;
}

py::dict coefficients(const Closure& c) {
  if (const auto* constant = dynamic_cast<const closure::ConstantDiffusivity*>(c.law.get()))
    return py::dict("D"_a = constant->value());
  if (const auto* bagnold = dynamic_cast<const closure::BagnoldDiffusivity*>(c.law.get()))
    return py::dict("b"_a = bagnold->coefficient());
  const auto& p = c.cluster_law->parameters();
  return py::dict("alpha0"_a = p.alpha.intercept, "alpha0_err"_a = p.alpha.intercept_err,
                  "alpha1"_a = p.alpha.slope, "alpha1_err"_a = p.alpha.slope_err,
                  "beta0"_a = p.beta.intercept, "beta0_err"_a = p.beta.intercept_err,
                  "beta1"_a = p.beta.slope, "beta1_err"_a = p.beta.slope_err,
                  "delta_v_exponent"_a = p.delta_v_exponent, "psi_exponent"_a = p.psi_exponent);
}

}  // namespace

std::shared_ptr<const closure::DiffusivityLaw> law_of(py::handle closure_object) {
  return closure_object.cast<const Closure&>().law;
}

void bind_closure(py::module_& m) {
  py::class_<closure::CalibrationRange>(m, "CalibrationRange",
                                        "The (I, C) box a calibration's DEM runs covered.")
      .def_readonly("I_min", &closure::CalibrationRange::inertial_min)
      .def_readonly("I_max", &closure::CalibrationRange::inertial_max)
      .def_readonly("C_min", &closure::CalibrationRange::cohesion_min)
      .def_readonly("C_max", &closure::CalibrationRange::cohesion_max)
      .def("contains", py::vectorize(&closure::CalibrationRange::contains), "I"_a, "C"_a = 0.0,
           "True where (I, C) lies inside the range (broadcasts like a numpy ufunc).")
      .def("__repr__", [](const closure::CalibrationRange& r) {
        return fmt::format("CalibrationRange(I in [{:g}, {:g}], C in [{:g}, {:g}])", r.inertial_min,
                           r.inertial_max, r.cohesion_min, r.cohesion_max);
      });
  py::class_<closure::CalibrationCell>(m, "CalibrationCell",
                                       "The DEM cell a calibration was measured in. In 2D the measured Psi "
                                       "and D grow with the cell size, so a closure applies to cells of "
                                       "this size.")
      .def_readonly("grains_x", &closure::CalibrationCell::grains_x)
      .def_readonly("grains_y", &closure::CalibrationCell::grains_y)
      .def_readonly("Ly_min", &closure::CalibrationCell::length_y_min,
                    "smallest cell height L_y over the runs [d]")
      .def_readonly("Ly_max", &closure::CalibrationCell::length_y_max,
                    "largest cell height L_y over the runs [d]")
      .def("describe", &closure::CalibrationCell::describe, "e.g. '40x40 grains, L_y = 40..51.1 d'")
      .def("__repr__",
           [](const closure::CalibrationCell& c) { return "CalibrationCell(" + c.describe() + ")"; });

  py::class_<Closure, std::shared_ptr<Closure>>(m, "Closure", R"doc(
A diffusivity law D(I, C), from granmix.load_closure, granmix.constant_law or granmix.bagnold_law.

Units: d = rho = P = 1, so t_i = 1 and the shear rate is I. D is in d^2/t_i (D/(shear rate d^2) = D/I),
delta_v in d/t_i, psi in t_i.

The methods take I (> 0) and C (>= 0, default 0) as scalars or array-likes and broadcast them like a
numpy ufunc: two scalars give a float, arrays give an array of the broadcast shape. Bad input raises
ValueError with the CLI's message (e.g. "-I = -0.1 is invalid; valid range: > 0"). A calibrated law
evaluated outside its calibrated (I, C) range issues one granmix.ClosureRangeWarning per call, with the
text `granmix closure eval` prints.
)doc")
      .def(
          "D",
          [](const Closure& c, const py::object& i, const py::object& k) {
            if (c.cluster_law != nullptr) return cluster_diffusivity(c, i, k);
            return evaluate(c, i, k, [&c](double inertial, double cohesion) {
              return c.law->diffusivity(state_at(inertial, cohesion));
            });
          },
          "I"_a, "C"_a = 0.0,
          "Diffusivity D [d^2/t_i] at inertial number I and cohesion number C (calibrated law: "
          "D = alpha(C)^2 beta(C) I^(2-2a-b), paper eq 10 with shear rate = I).")
      .def(
          "delta_v",
          [](const Closure& c, const py::object& i, const py::object& k) {
            const auto& law = require_cluster_law(c, "delta_v");
            return evaluate(c, i, k,
                            [&law](double i, double k) { return law.velocity_fluctuation(state_at(i, k)); });
          },
          "I"_a, "C"_a = 0.0,
          "Velocity fluctuation delta_v [d/t_i] = alpha(C) I^(1-a) (paper eq 8); calibrated laws only "
          "(ValueError otherwise).")
      .def(
          "psi",
          [](const Closure& c, const py::object& i, const py::object& k) {
            const auto& law = require_cluster_law(c, "psi");
            return evaluate(c, i, k,
                            [&law](double i, double k) { return law.persistence_time(state_at(i, k)); });
          },
          "I"_a, "C"_a = 0.0,
          "Persistence time psi [t_i] = beta(C) I^-b (paper eq 8); calibrated laws only (ValueError "
          "otherwise).")
      .def(
          "cluster_size",
          [](const Closure& c, const py::object& i, const py::object& k) {
            const auto& law = require_cluster_law(c, "cluster_size");
            return evaluate(c, i, k, [&law](double i, double k) { return law.cluster_size(state_at(i, k)); });
          },
          "I"_a, "C"_a = 0.0,
          "Cluster size l = delta_v/shear rate [d] (paper eq 9); calibrated laws only. The cluster lifetime "
          "T equals psi.")
      .def(
          "inside_range",
          [](const Closure& c, const py::object& i, const py::object& k) -> py::object {
            if (!c.calibration) return py::vectorize([](double, double) { return true; })(i, k);
            return py::vectorize([&c](double inertial, double cohesion) {
              return c.calibration->range.contains(inertial, cohesion);
            })(i, k);
          },
          "I"_a, "C"_a = 0.0,
          "True where (I, C) lies inside the calibrated range (everywhere for a hand-written law). Issues no "
          "warning.")
      .def(
          "friction",
          [](const Closure& c, const py::object& i, const py::object& k) {
            const auto& law = require_rheology(c, "friction");
            return evaluate(c, i, k, [&law](double i, double k) { return law.friction(i, k); });
          },
          "I"_a, "C"_a = 0.0,
          "Friction coefficient mu = tau/P of steady homogeneous shear, mu_s + (mu_2 - mu_s)/(1 + I0/I) with "
          "coefficients linear in C (closure/rheology.hpp); closures with a rheology only (ValueError "
          "otherwise).")
      .def(
          "packing_fraction",
          [](const Closure& c, const py::object& i, const py::object& k) {
            const auto& law = require_rheology(c, "packing_fraction");
            return evaluate(c, i, k, [&law](double i, double k) { return law.packing_fraction(i, k); });
          },
          "I"_a, "C"_a = 0.0,
          "Packing fraction phi = phi_0 - phi_1 I (coefficients linear in C); rheology only.")
      .def(
          "inertial_number",
          [](const Closure& c, const py::object& mu, const py::object& k) {
            const auto& law = require_rheology(c, "inertial_number");
            return py::vectorize([&law](double friction, double cohesion) {
              const auto inertial = law.inertial_number(friction, cohesion);
              return inertial ? *inertial : std::numeric_limits<double>::quiet_NaN();
            })(mu, k);
          },
          "mu"_a, "C"_a = 0.0,
          "The inverse of friction(I, C): the I at which steady shear has friction mu; NaN where none does "
          "(mu <= mu_s: the grains do not flow, a plug; or mu >= mu_2). Broadcasts; no range warning.")
      .def_property_readonly(
          "has_rheology", [](const Closure& c) { return c.rheology.has_value(); },
          "True when the closure carries the calibrated rheology mu(I, C), phi(I, C).")
      .def_property_readonly(
          "path",
          [](const Closure& c) -> py::object {
            return c.path.empty() ? py::object(py::none()) : py::str(c.path);
          },
          "The closure file, or None for a law built in Python.")
      .def_property_readonly(
          "law", [](const Closure& c) { return c.law_choice; },
          "'paper' | 'free' | 'bagnold' for a calibration's closure.json (the law chosen from "
          "it), 'constant' | 'bagnold' for a hand-written law.")
      .def_property_readonly(
          "calibrated", [](const Closure& c) { return c.calibration.has_value(); },
          "True for a calibration's closure.json (it has a range and a cell).")
      .def_property_readonly(
          "name", [](const Closure& c) { return c.law->name(); },
          "The law with its coefficients, as written into granmix outputs.")
      .def_property_readonly(
          "range",
          [](const Closure& c) -> py::object {
            return c.calibration ? py::cast(c.calibration->range) : py::object(py::none());
          },
          "granmix.CalibrationRange of a calibration's closure.json, else None.")
      .def_property_readonly(
          "cell",
          [](const Closure& c) -> py::object {
            return c.calibration ? py::cast(c.calibration->cell) : py::object(py::none());
          },
          "granmix.CalibrationCell of a calibration's closure.json, else None.")
      .def_property_readonly(
          "has_cell_size_law",
          [](const Closure& c) { return c.calibration && c.calibration->cell_size_law.has_value(); },
          "True when the closure carries a cell-size law (cell_size_factor gives numbers, not None).")
      .def(
          "cell_size_factor",
          [](const Closure& c, double grains, double cohesion, double inertial) -> py::object {
            if (!c.calibration || !c.calibration->cell_size_law) return py::none();
            return py::cast(c.calibration->cell_size_law->factor(
                inertial, cohesion, grains, static_cast<double>(c.calibration->cell.grains_y)));
          },
          "grains"_a, "C"_a = 0.0, "I"_a = 0.1,
          "D(N)/D(N_cal) of the cell-size law the closure carries, at (I, C) for a square cell of N grains "
          "across (closure/cell_size_law.hpp: per measured (I, C) series a power law, a converging "
          "1 + r/N or a saturating 1/(1 + (xi/N)^q), interpolated in C and ln I; granmix mix applies it "
          "for cell_grains=N); None when the closure carries no such law.")
      .def_property_readonly("coefficients", &coefficients, R"doc(
The law's coefficients as a dict: calibrated laws alpha0, alpha1, beta0, beta1 (with *_err standard
errors) and delta_v_exponent a, psi_exponent b, so that D = I * (alpha0 + alpha1 C)^2 (beta0 + beta1 C)
* I^(1-2a-b); Bagnold laws b (D = b I); constant laws D.)doc")
      .def("__repr__", [](const Closure& c) {
        return fmt::format("granmix.Closure(law='{}', {}{})", c.law_choice, c.law->name(),
                           c.path.empty() ? "" : ", path='" + c.path + "'");
      });

  m.def("load_closure", &load, "path"_a, "law"_a = py::none(), R"doc(
Loads a closure file: a calibration's closure.json (from `granmix calibrate`, e.g. the shipped
data/closure_reference.json) or a hand-written comparison law, {"law": "constant", "D": 0.01} or
{"law": "bagnold", "b": 0.042}.

law: which law to build from a calibration's file: 'best' (the default, as the CLI's --closure-law:
the law the file's law_selection records as reproducing its cases' D_einstein with the lowest
chi2/dof), 'paper' (exponents 0.5 and 0.75), 'free' (the fitted exponents) or 'bagnold' (the fitted
Bagnold b). Closure.law names the law built ('best' resolved). A hand-written file's law is fixed by
the file and `law` is ignored, as in the CLI.

Raises ValueError with the CLI's one-line message for a missing, unreadable or invalid file or an
unknown law.)doc");
  m.def(
      "constant_law",
      [](double diffusivity) {
        auto c = std::make_shared<Closure>();
        c->law = std::make_shared<closure::ConstantDiffusivity>(diffusivity);
        c->law_choice = "constant";
        return c;
      },
      "D"_a, "A constant diffusivity D > 0 [d^2/t_i] (a verification baseline), as {\"law\": \"constant\"}.");
  m.def(
      "bagnold_law",
      [](double coefficient) {
        auto c = std::make_shared<Closure>();
        c->law = std::make_shared<closure::BagnoldDiffusivity>(coefficient);
        c->law_choice = "bagnold";
        return c;
      },
      "b"_a = closure::BagnoldDiffusivity::segregation_model_coefficient,
      "Bagnold scaling D = b d^2 shear rate = b I [d^2/t_i] (paper eq 1); b = 0.042 is the constant of "
      "continuum segregation models.");

  py::class_<closure::CellSizeLaw>(m, "CellSizeLaw", R"doc(
How D carries from the calibration cell to another cell size (closure/cell_size_law.hpp): per measured
(I, C) series a power law (N/N_cal)^p, a converging (1 + r/N)/(1 + r/N_cal) or a saturating
(1 + (xi/N_cal)^q)/(1 + (xi/N)^q), interpolated linearly in C and then in ln I, held beyond the measured
range. From granmix.load_cell_size_law, or carried by a closure (Closure.cell_size_factor).)doc")
      .def(
          "factor",
          [](const closure::CellSizeLaw& law, double grains, double cohesion, double inertial,
             double calibration_grains) { return law.factor(inertial, cohesion, grains, calibration_grains); },
          "grains"_a, "C"_a, "I"_a, "calibration_grains"_a,
          "D(N)/D(N_cal) at (I, C) for a square cell of N = grains across, calibrated in one of "
          "calibration_grains across.")
      .def(
          "factor_err",
          [](const closure::CellSizeLaw& law, double grains, double cohesion, double inertial,
             double calibration_grains) { return law.factor_err(inertial, cohesion, grains, calibration_grains); },
          "grains"_a, "C"_a, "I"_a, "calibration_grains"_a, "The standard error of factor().")
      .def(
          "covers",
          [](const closure::CellSizeLaw& law, double grains, double cohesion, double inertial) {
            return law.covers(inertial, cohesion, grains);
          },
          "grains"_a, "C"_a, "I"_a, "True when (I, C) and N lie within the measured series and cells.")
      .def("describe", &closure::CellSizeLaw::describe, "The measured series, one line.")
      .def("describe_at", &closure::CellSizeLaw::describe_at, "I"_a,
           "The series the factor at I is made of, one line.")
      .def_readonly("source", &closure::CellSizeLaw::source, "Where the law was measured.");
  m.attr("cell_size_law_form") = std::string(closure::cell_size_law_form);
  m.def(
      "load_cell_size_law", [](const std::filesystem::path& path) { return closure::load_cell_size_law(path); },
      "path"_a, R"doc(
The cell_size_law block of a JSON file (data/cell_size_law.json, written by validation/finite_size.py;
or a closure.json that carries one), validated. Raises ValueError with the CLI's one-line message for a
missing or invalid file.)doc");

  // The paper's own fits (closure/paper_law.hpp), for tables and figures that compare with them.
  auto paper = m.def_submodule("paper", R"doc(The paper's own fits (Macaulay & Rognon eqs 8 and 10), from
closure/paper_law.hpp: alpha(C) = alpha0 + alpha1 C, beta(C) = beta0 + beta1 C, delta_v(I, C) =
alpha I^-0.5 [shear rate d], psi(I, C) = beta I^-0.75 [t_i], D(I, C) = alpha^2 beta I^-0.75
[shear rate d^2]. The functions broadcast like numpy ufuncs.)doc");
  paper.attr("alpha0") = closure::paper::alpha0;
  paper.attr("alpha1") = closure::paper::alpha1;
  paper.attr("beta0") = closure::paper::beta0;
  paper.attr("beta1") = closure::paper::beta1;
  paper.attr("delta_v_exponent") = closure::paper::delta_v_exponent;
  paper.attr("psi_exponent") = closure::paper::psi_exponent;
  paper.def("alpha", py::vectorize(&closure::paper::alpha), "C"_a, "alpha(C) = alpha0 + alpha1 C (eq 8)");
  paper.def("beta", py::vectorize(&closure::paper::beta), "C"_a, "beta(C) = beta0 + beta1 C (eq 8)");
  paper.def("delta_v", py::vectorize(&closure::paper::velocity_fluctuation_over_shear_rate), "I"_a,
            "C"_a = 0.0, "delta_v / (shear rate d) = alpha(C) I^-0.5 (eq 8)");
  paper.def("psi", py::vectorize(&closure::paper::persistence_time), "I"_a, "C"_a = 0.0,
            "Psi / t_i = beta(C) I^-0.75 (eq 8)");
  paper.def("D", py::vectorize(&closure::paper::diffusivity_over_shear_rate), "I"_a, "C"_a = 0.0,
            "D / (shear rate d^2) = alpha(C)^2 beta(C) I^-0.75 (eq 10)");
}

}  // namespace granmix::python
