#include "common/shear_summary.hpp"

#include "common/json_reader.hpp"

namespace granmix::common {

ShearSummary read_shear_summary(const std::filesystem::path& summary_json, bool require_results) {
  const nlohmann::json doc = parse_json_file(summary_json);
  const JsonReader r{summary_json};
  ShearSummary s;
  const auto& inputs = r.child(doc, "", "inputs");
  const auto& parameters = r.child(inputs, "inputs", "parameters");
  const std::string p = "inputs.parameters";
  s.inertial_number = r.finite(parameters, p, "inertial_number");
  s.cohesion_number = r.finite(parameters, p, "cohesion_number");
  s.grains_x = r.integer(parameters, p, "grains_x");
  s.grains_y = r.integer(parameters, p, "grains_y");
  s.measure_strain = r.finite(parameters, p, "measure_strain");
  s.transient_strain = r.finite(parameters, p, "transient_strain");
  const auto& seed = r.child(parameters, p, "seed");
  if (!seed.is_number_unsigned() && !seed.is_number_integer()) r.fail(p + ".seed", "must be an integer");
  s.seed = seed.get<std::uint64_t>();
  // Runs from before the modulated cell existed have no modulation: a homogeneous cell.
  if (parameters.contains("modulation")) s.modulation = r.finite(parameters, p, "modulation");
  s.has_local_diffusion = doc.contains("local_diffusion");
  const auto& box = r.child(inputs, "inputs", "box");
  s.length_x = r.finite(box, "inputs.box", "Lx");
  s.length_y = r.finite(box, "inputs.box", "Ly");
  s.has_diffusion = doc.contains("diffusion");
  if (s.has_diffusion || require_results) {
    const auto& diffusion = r.child(doc, "", "diffusion");
    const std::string d = "diffusion";
    s.delta_v = r.finite(diffusion, d, "delta_v");
    s.delta_v_err = r.finite(diffusion, d, "delta_v_err");
    s.psi = r.finite(diffusion, d, "psi");
    s.psi_err = r.finite(diffusion, d, "psi_err");
    s.d_einstein = r.finite(diffusion, d, "D_einstein");
    s.d_einstein_err = r.finite(diffusion, d, "D_einstein_err");
    s.d_green_kubo = r.finite(diffusion, d, "D_green_kubo");
    s.d_green_kubo_err = r.finite(diffusion, d, "D_green_kubo_err");
  }
  s.has_rheology = doc.contains("rheology");
  if (s.has_rheology || require_results) {
    const auto& rheology = r.child(doc, "", "rheology");
    s.friction = r.finite(rheology, "rheology", "mu");
    s.friction_err = r.finite(rheology, "rheology", "mu_err");
    s.packing_fraction = r.finite(rheology, "rheology", "phi");
    s.packing_fraction_err = r.finite(rheology, "rheology", "phi_err");
  }
  return s;
}

}  // namespace granmix::common

namespace granmix::common {

ShearRunCell read_shear_run_cell(const std::filesystem::path& run_directory, const std::string& option) {
  const auto path = run_directory / "summary.json";
  if (!std::filesystem::exists(path))
    throw std::invalid_argument(option + " = '" + run_directory.string() + "' is invalid: " + path.string() +
                                " does not exist");
  try {
    const auto summary = read_shear_summary(path, /*require_results=*/false);
    if (!(summary.length_x > 0.0) || !(summary.length_y > 0.0) || summary.grains_y <= 0)
      throw std::invalid_argument(path.string() +
                                  ": inputs.box Lx, Ly and inputs.parameters.grains_y must be > 0");
    return {summary.length_x, summary.length_y, summary.grains_y};
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + ": " + e.what());
  }
}

}  // namespace granmix::common
