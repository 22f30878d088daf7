#pragma once
// closure.json: the file a calibration writes and the continuum model reads (layout in
// docs/calibration.md), and the reader of one DEM case's summary.json. JSON stays inside the .cpp.
//
// load_closure also accepts two hand-written forms for the comparison laws:
//   {"law": "constant", "D": 0.01}      D [d²/t_i]
//   {"law": "bagnold",  "b": 0.042}     D = b d²γ̇ (paper eq 1)
#include <filesystem>
#include <memory>
#include <string>

#include "closure/calibration.hpp"
#include "closure/diffusivity_law.hpp"
#include "closure/rheology.hpp"

namespace granmix::closure {

// Which law to build from a calibration's closure.json.
enum class ClosureLawChoice {
  best,                        // the law closure.json records as reproducing its cases' D best (χ²)
  calibrated_paper_exponents,  // α(C), β(C) with a = 0.5, b = 0.75 (eq 10)
  calibrated_free_exponents,   // α(C), β(C) with the fitted common exponents a, b
  fitted_bagnold,              // D = b d²γ̇ with the b fitted to the same runs
};
// The default of every command and function that evaluates a closure file.
inline constexpr ClosureLawChoice default_closure_law_choice = ClosureLawChoice::best;
// "best", "paper", "free", "bagnold" (the one table: closure_file.cpp); throws std::invalid_argument
// naming the valid choices.
ClosureLawChoice closure_law_choice_from_string(const std::string& text);
std::string to_string(ClosureLawChoice choice);
// "best | paper | free | bagnold", with what each means, for help texts.
std::string closure_law_choice_help();

// The closure.json text of a calibration. `missing_cases` names the requested cases that did not
// finish (recorded so that a partial sweep says so).
std::string closure_json_text(const Calibration& calibration,
                              const std::vector<std::string>& missing_cases = {});

// Builds the law a closure file describes; `best` reads closure.json's law_selection.preferred (a file
// written before granmix recorded it names the refit to run). Throws std::invalid_argument naming the file
// and the missing or bad key (non-finite or out-of-range coefficient, unknown "law", unreadable JSON).
std::unique_ptr<DiffusivityLaw> load_closure(const std::filesystem::path& path,
                                             ClosureLawChoice choice = default_closure_law_choice);

// `best` resolved to the law the closure file records as preferred (paper, free or bagnold); any other
// choice, and any choice for a hand-written law, is returned unchanged. Same errors as load_closure.
ClosureLawChoice resolve_closure_law_choice(const std::filesystem::path& path, ClosureLawChoice choice);

// The `cell_size_law` block of a JSON file (data/cell_size_law.json from validation/finite_size.py, or a
// closure.json that carries one). Same errors as load_closure.
CellSizeLaw load_cell_size_law(const std::filesystem::path& path);

// The calibrated law's parameters from a calibration's closure.json (same errors as load_closure).
CalibratedLawParameters load_calibrated_law(const std::filesystem::path& path, ExponentChoice choice);

// The rheology μ(I, C), φ(I, C) a calibration's closure.json carries (rheology.hpp). Throws
// std::invalid_argument naming the file when it has none (calibrated by an older granmix: refit with
// `granmix calibrate --fit-only DIR`) or a bad coefficient.
RheologyLaw load_rheology(const std::filesystem::path& path);

// Reads one `granmix shear` summary.json into a measurement. Throws std::invalid_argument naming the
// file and the first missing or non-finite key (a summary without the `diffusion` block is incomplete).
CaseMeasurement read_case_summary(const std::filesystem::path& summary_json, const std::string& case_name);

}  // namespace granmix::closure
