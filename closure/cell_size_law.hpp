#pragma once
// How D carries from the calibration cell to another cell (issue 11, docs/finite-size.md). In the 2D
// sheared cell the way D depends on the cell side L depends on the inertial number: at I = 0.1, C = 0 D
// grows over 20–400 grains nearly as a power of L but bends over (a pure power law and D_∞ + a/L are both
// rejected; D_∞/(1 + (ξ/L)^q) with ξ ≈ 60 grains is not), while at I = 0.02 it converges as
// D_E = D_∞ (1 + r/L) with r ≈ −11 grains (the power law is rejected there). A cell-size law is therefore
// a table of measured (I, C) series, each with the form its own data chose (validation/finite_size.py:
// the simplest form the data do not reject once the errors carry the seed-to-seed scatter, else the
// lowest χ²/ν):
//   power:      D(N)/D(N_cal) = (N/N_cal)^p
//   converging: D(N)/D(N_cal) = (1 + r/N)/(1 + r/N_cal)
//   saturating: D(N)/D(N_cal) = (1 + (ξ/N_cal)^q)/(1 + (ξ/N)^q), i.e. D = D_∞/(1 + (ξ/N)^q): a power law
//               N^q in cells well below ξ grains that converges above them (I = 0.1, C = 0 over 20–400).
// N grains across a square cell. Between series, ln[D(N)/D(N_cal)] is interpolated linearly in C among
// the series at one I and then linearly in ln I between the measured I (held constant beyond the ends,
// which `covers` reports as an extrapolation).
#include <string>
#include <string_view>
#include <vector>

namespace granmix::closure {

enum class CellSizeForm { power, converging, saturating };

struct CellSizeFormName {
  CellSizeForm form;
  std::string_view name;
};
inline constexpr CellSizeFormName cell_size_form_names[] = {{CellSizeForm::power, "power"},
                                                            {CellSizeForm::converging, "converging"},
                                                            {CellSizeForm::saturating, "saturating"}};
std::string_view to_string(CellSizeForm form);
// Throws std::invalid_argument naming the valid values.
CellSizeForm parse_cell_size_form(std::string_view name);

// What the law's series mean, as the "form" key of every cell_size_law block says it (closure files and
// data/cell_size_law.json, which validation/finite_size.py writes with this text via the Python module).
inline constexpr std::string_view cell_size_law_form =
    "per (I, C) series, the form its data chose: power D(N)/D(N_cal) = (N/N_cal)^p (shape p), "
    "converging D(N)/D(N_cal) = (1 + r/N)/(1 + r/N_cal) (shape r, grains), or saturating "
    "D(N)/D(N_cal) = (1 + (xi/N_cal)^q)/(1 + (xi/N)^q) (shape xi, grains; exponent q; correlation of "
    "xi and q); N grains across a square cell; ln factor linear in C between series at one I, then "
    "linear in ln I, held beyond";

// One finite-size series: D_E measured against the cell side at fixed (I, C).
struct CellSizeSeries {
  double inertial_number = 0.0;  // I of the series [-]
  double cohesion_number = 0.0;  // C of the series [-]
  CellSizeForm form = CellSizeForm::power;
  // p of the power law [-], r of the converging law [grains], or ξ of the saturating law [grains].
  double shape = 0.0;
  double shape_err = 0.0;                     // standard error of shape
  double grains_min = 0.0, grains_max = 0.0;  // the cell sides the series covered [grains]
  double chi2_per_dof = 0.0;                  // of the chosen form (informational)
  // The saturating law's second parameter q [-], its standard error and the correlation coefficient of
  // the fitted (ξ, q) (strongly correlated: a larger ξ goes with a smaller q); unused by the other forms.
  double exponent = 0.0;
  double exponent_err = 0.0;
  double shape_exponent_correlation = 0.0;

  // ln[D(N)/D(N_cal)] and its standard error from the parameter errors (with their correlation). Throws
  // std::invalid_argument when a converging law is asked for a cell at or below its pole (N <= −r).
  double log_factor(double grains, double calibration_grains) const;
  double log_factor_err(double grains, double calibration_grains) const;
};

struct CellSizeLaw {
  std::vector<CellSizeSeries> series;  // sorted by I, then C; each (I, C) once
  std::string source;                  // where it was measured (script, doc)

  // Throws std::invalid_argument naming the key: at least one series, I > 0, C >= 0, sorted and
  // distinct, finite shape, shape_err >= 0, |p| <= 2, 0 < grains_min <= grains_max, a converging law's
  // pole below its smallest cell, a saturating law's ξ > 0, 0 < q <= 4 and |correlation| <= 1.
  void validate() const;
  // D(N)/D(N_cal) at (I, C), interpolated as the header says, and its standard error.
  double factor(double inertial_number, double cohesion_number, double grains,
                double calibration_grains) const;
  double factor_err(double inertial_number, double cohesion_number, double grains,
                    double calibration_grains) const;
  // True when I lies within the measured I, C within the C of the series at the bracketing I, and N
  // within the cells of the series the factor is made of (at each bracketing I, the one or two series
  // that bracket C).
  bool covers(double inertial_number, double cohesion_number, double grains) const;
  // One line for messages: "I = 0.02: C = 0 converging, r = −9.8 ± 0.8 (20..200 grains); I = 0.1: ...".
  std::string describe() const;
  // The same for the series that the factor at I is made of (the one or two measured I bracketing it).
  std::string describe_at(double inertial_number) const;
};

}  // namespace granmix::closure
