#include "dem/parameters.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "dem/body_force.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

namespace {

template <typename T>
void require(bool ok, const char* key, T value, const char* valid) {
  if (ok) return;
  std::ostringstream message;
  message << key << " = " << value << " is out of range; valid: " << valid;
  throw std::invalid_argument(message.str());
}

// Grain counts are kept below 2^31 so ids fit the 32-bit halves of pair keys.
constexpr long long max_grains = 1LL << 31;

}  // namespace

void ShearCellParameters::validate() const {
  require(grains_x >= 4, "grains_x", grains_x, ">= 4");
  require(grains_y >= 4, "grains_y", grains_y, ">= 4");
  require(static_cast<long long>(grains_x) * grains_y < max_grains, "grains", grains_x * 1.0 * grains_y,
          "grains_x*grains_y < 2^31");
  require(diameter_min > 0.0 && diameter_min <= 1.0, "diameter_min", diameter_min, "(0, 1] d");
  require(diameter_max >= 1.0 && diameter_max < 2.0, "diameter_max", diameter_max, "[1, 2) d");
  require(std::abs(0.5 * (diameter_min + diameter_max) - 1.0) < 1e-12, "diameter_min/diameter_max",
          0.5 * (diameter_min + diameter_max), "mean diameter (min+max)/2 = 1 (the unit of length)");
  require(inertial_number > 0.0 && inertial_number <= 1.0, "inertial_number", inertial_number, "(0, 1]");
  require(cohesion_number >= 0.0 && cohesion_number <= 100.0, "cohesion_number", cohesion_number, "[0, 100]");
  require(std::isfinite(modulation) && modulation >= 0.0 && modulation <= 1.0, "modulation", modulation,
          "[0, 1] (the stress ratio varies by ± modulation)");
  require(allow_plug == 0 || allow_plug == 1, "allow_plug", allow_plug, "0 or 1");
  if (modulation > 0.0 && allow_plug == 0 && modulation >= max_flowing_modulation(inertial_number)) {
    std::ostringstream message;
    message << "modulation = " << modulation << " stops the flow somewhere at I = " << inertial_number
            << ": mu(I) = mu_s + " << rheology_estimate_friction_slope << " I predicts I(y) down to "
            << predicted_min_inertial_number(inertial_number, modulation) << ", below the quasi-static bound "
            << quasi_static_inertial_number << " (a plug); valid: modulation < "
            << max_flowing_modulation(inertial_number)
            << ", or allow_plug = 1 (--allow-plug) to run it anyway";
    throw std::invalid_argument(message.str());
  }
  require(normal_stiffness >= 1e2 && normal_stiffness <= 1e8, "normal_stiffness", normal_stiffness,
          "[1e2, 1e8] (k_n/(Pd))");
  require(stiffness_ratio > 0.0 && stiffness_ratio <= 1.0, "stiffness_ratio", stiffness_ratio,
          "(0, 1] (k_t/k_n)");
  require(restitution > 0.0 && restitution <= 1.0, "restitution", restitution, "(0, 1]");
  require(friction >= 0.0 && friction <= 10.0, "friction", friction, "[0, 10]");
  require(adhesion_range >= 0.0 && adhesion_range <= 0.5, "adhesion_range", adhesion_range,
          "[0, 0.5] d (0: adhesion in contact only)");
  require(steps_per_contact_time >= 5.0 && steps_per_contact_time <= 1000.0, "steps_per_contact_time",
          steps_per_contact_time, "[5, 1000]");
  require(skin > 0.0 && skin <= 1.0, "skin", skin, "(0, 1] d");
  require(reorder_interval >= 0, "reorder_interval", reorder_interval, ">= 0 (0: never)");
  require(tile_grains >= -1, "tile_grains", tile_grains,
          ">= -1 (0: the untiled step, -1: by the cell's size)");
  require(barostat_time > 0.0 && std::isfinite(barostat_time), "barostat_time", barostat_time, "> 0 t_i");
  require(initial_packing_fraction >= 0.05 && initial_packing_fraction <= 0.5, "initial_packing_fraction",
          initial_packing_fraction, "[0.05, 0.5]");
  require(preparation_time >= 0.0 && std::isfinite(preparation_time), "preparation_time", preparation_time,
          ">= 0 t_i");
  require(transient_strain >= 0.0 && std::isfinite(transient_strain), "transient_strain", transient_strain,
          ">= 0");
  require(measure_strain > 0.0 && std::isfinite(measure_strain), "measure_strain", measure_strain, "> 0");
  require(sample_strain > 0.0 && sample_strain <= measure_strain, "sample_strain", sample_strain,
          "(0, measure_strain]");
  require(checkpoint_strain > 0.0 && std::isfinite(checkpoint_strain), "checkpoint_strain", checkpoint_strain,
          "> 0, finite");
  require(threads >= 1 && threads <= 256, "threads", threads, "[1, 256]");
  // The explicit (Euler) update of L_y relaxes σ_yy − P at the rate K/(P τ_p), K the cell's
  // compression modulus, and is stable for dt·K/(P τ_p) < 2. An affine compression of a 2D packing
  // gives K ≈ (Z φ/π)(k_n/d)·⟨n_y⁴⟩·4 < k_n/d, so τ_p > ½ (k_n/(Pd)) dt is sufficient.
  const auto derived = derive(*this);
  require(barostat_time > 0.5 * normal_stiffness * derived.time_step, "barostat_time", barostat_time,
          "> (k_n/(Pd))·dt/2 for a stable barostat");
}

DerivedQuantities derive(const ShearCellParameters& params) {
  DerivedQuantities d{};
  d.shear_rate = params.inertial_number;      // t_i = 1
  d.adhesion_force = params.cohesion_number;  // P = d = 1
  d.damping_ratio = restitution_to_damping_ratio(params.restitution);
  const double small_mass = disc_mass(0.5 * params.diameter_min);
  LinearSpringDashpot law = make_contact_law(params);
  d.contact_time_min = contact_time(law, 0.5 * small_mass);
  d.time_step = d.contact_time_min / params.steps_per_contact_time;
  d.strain_per_step = d.shear_rate * d.time_step;
  d.grain_count = static_cast<std::int64_t>(params.grains_x) * params.grains_y;
  d.length_x = params.grains_x * std::sqrt(mean_grain_area(params) / typical_flowing_packing_fraction);
  return d;
}

double mean_grain_area(const ShearCellParameters& params) {
  // Mean disc area for uniform diameters on [a, b]: π/4 · (a² + ab + b²)/3.
  const double a = params.diameter_min, b = params.diameter_max;
  return std::numbers::pi / 4.0 * (a * a + a * b + b * b) / 3.0;
}

SteadyCell steady_cell(const ShearCellParameters& params, double packing_fraction) {
  if (!(packing_fraction > 0.0 && packing_fraction <= 1.0))
    throw std::invalid_argument("packing fraction = " + std::to_string(packing_fraction) +
                                " is invalid; valid range: (0, 1]");
  const double length_x = derive(params).length_x;
  const double grain_area = static_cast<double>(params.grains_x) * params.grains_y * mean_grain_area(params);
  return {length_x, grain_area / (packing_fraction * length_x)};
}

LinearSpringDashpot make_contact_law(const ShearCellParameters& params) {
  LinearSpringDashpot law;
  law.normal_stiffness = params.normal_stiffness;
  law.tangential_stiffness = params.stiffness_ratio * params.normal_stiffness;
  law.damping_ratio = restitution_to_damping_ratio(params.restitution);
  law.friction = params.friction;
  law.adhesion = params.cohesion_number;
  law.adhesion_range = params.adhesion_range;
  law.friction_cap = params.friction_cap;
  return law;
}

const char* to_string(FrictionCap cap) {
  return common::enum_name<FrictionCap>(friction_cap_names, cap);
}

FrictionCap friction_cap_from_string(const std::string& name) {
  return common::parse_enum<FrictionCap>(friction_cap_names, "friction_cap", name);
}

}  // namespace granmix::dem
