#include "dem/parameters_json.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <variant>

#include "common/version.hpp"

namespace granmix::dem {

namespace {

using Member = std::variant<int ShearCellParameters::*, double ShearCellParameters::*,
                            std::uint64_t ShearCellParameters::*, FrictionCap ShearCellParameters::*>;

struct Key {
  const char* name;
  Member member;
  const char* meaning;
};

const std::vector<Key>& keys() {
  using P = ShearCellParameters;
  static const std::vector<Key> table{
      {"grains_x", &P::grains_x, "grains across"},
      {"grains_y", &P::grains_y, "grains high"},
      {"diameter_min", &P::diameter_min, "smallest diameter [d]"},
      {"diameter_max", &P::diameter_max, "largest diameter [d]"},
      {"inertial_number", &P::inertial_number, "I = γ̇ t_i"},
      {"cohesion_number", &P::cohesion_number, "C = f0/(Pd²)"},
      {"modulation", &P::modulation,
       "stress modulation A of the body force, tau(y)/P = mu0 + A cos(2 pi y/L_y)"},
      {"allow_plug", &P::allow_plug, "1: run a modulation predicted to stop the flow somewhere"},
      {"normal_stiffness", &P::normal_stiffness, "k_n/(Pd)"},
      {"stiffness_ratio", &P::stiffness_ratio, "k_t/k_n"},
      {"restitution", &P::restitution, "binary-collision restitution e"},
      {"friction", &P::friction, "contact friction μ"},
      {"friction_cap", &P::friction_cap,
       "normal load capping friction: elastic (k_n δ), total (f_n) or damped (|k_n δ + η δ̇|, LAMMPS)"},
      {"adhesion_range", &P::adhesion_range,
       "adhesion also acts between surfaces apart by less than this [d]"},
      {"steps_per_contact_time", &P::steps_per_contact_time, "dt = t_c(smallest pair)/n"},
      {"skin", &P::skin, "Verlet skin [d]"},
      {"reorder_interval", &P::reorder_interval,
       "list builds between spatial re-sorts of the grains (0: never)"},
      {"tile_grains", &P::tile_grains, "grains per tile of the tiled step (0: untiled, -1: by cell size)"},
      {"barostat_time", &P::barostat_time, "τ_p [t_i]"},
      {"initial_packing_fraction", &P::initial_packing_fraction, "loose random packing before compression"},
      {"preparation_time", &P::preparation_time, "compression at zero shear [t_i]"},
      {"transient_strain", &P::transient_strain, "discarded sheared strain"},
      {"measure_strain", &P::measure_strain, "measured strain"},
      {"sample_strain", &P::sample_strain, "strain between time-series samples"},
      {"checkpoint_strain", &P::checkpoint_strain, "strain between checkpoints"},
      {"seed", &P::seed, "random seed of the packing"},
      {"threads", &P::threads, "OpenMP threads"},
  };
  return table;
}

const Key& find_key(const std::string& name) {
  for (const auto& key : keys())
    if (name == key.name) return key;
  std::string valid;
  for (const auto& key : keys()) valid += (valid.empty() ? "" : ", ") + std::string(key.name);
  throw std::invalid_argument("unknown parameter '" + name + "'; valid keys: " + valid);
}

}  // namespace

std::vector<std::string> parameter_keys() {
  std::vector<std::string> names;
  for (const auto& key : keys()) names.emplace_back(key.name);
  return names;
}

void set_parameter(ShearCellParameters& params, const std::string& name, const nlohmann::json& value) {
  const Key& key = find_key(name);
  auto wrong_type = [&](const char* expected) {
    return std::invalid_argument(name + " = " + value.dump() + " has the wrong type; expected " + expected);
  };
  std::visit(
      [&](auto member) {
        using T = std::remove_cvref_t<decltype(params.*member)>;
        if constexpr (std::is_same_v<T, double>) {
          if (!value.is_number()) throw wrong_type("a number");
          params.*member = value.get<double>();
        } else if constexpr (std::is_same_v<T, int>) {
          if (!value.is_number_integer()) throw wrong_type("an integer");
          const auto v = value.get<long long>();
          if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
            throw wrong_type("a 32-bit integer");
          params.*member = static_cast<int>(v);
        } else if constexpr (std::is_same_v<T, std::uint64_t>) {
          if (!value.is_number_integer() ||
              (value.is_number_integer() && !value.is_number_unsigned() && value.get<long long>() < 0))
            throw wrong_type("a non-negative integer");
          params.*member = value.get<std::uint64_t>();
        } else {
          if (!value.is_string()) throw wrong_type("\"elastic\" or \"total\"");
          params.*member = friction_cap_from_string(value.get<std::string>());
        }
      },
      key.member);
}

nlohmann::json to_json(const ShearCellParameters& params) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& key : keys()) {
    std::visit(
        [&](auto member) {
          using T = std::remove_cvref_t<decltype(params.*member)>;
          if constexpr (std::is_same_v<T, FrictionCap>)
            out[key.name] = to_string(params.*member);
          else
            out[key.name] = params.*member;
        },
        key.member);
  }
  return out;
}

ShearCellParameters parameters_from_json(const nlohmann::json& object, ShearCellParameters base) {
  if (!object.is_object()) throw std::invalid_argument("parameters must be a JSON/TOML table of key = value");
  for (const auto& [name, value] : object.items()) set_parameter(base, name, value);
  return base;
}

nlohmann::json resolved_inputs(const ShearCellParameters& params) {
  const auto derived = derive(params);
  nlohmann::json inputs;
  inputs["parameters"] = to_json(params);
  inputs["dimensionless"] = {{"inertial_number", params.inertial_number},
                             {"cohesion_number", params.cohesion_number},
                             {"normal_stiffness_kn_over_Pd", params.normal_stiffness},
                             {"restitution", params.restitution},
                             {"friction", params.friction},
                             {"stiffness_ratio_kt_over_kn", params.stiffness_ratio}};
  inputs["derived"] = {
      {"shear_rate", derived.shear_rate},       {"adhesion_force", derived.adhesion_force},
      {"damping_ratio", derived.damping_ratio}, {"contact_time_min", derived.contact_time_min},
      {"time_step", derived.time_step},         {"strain_per_step", derived.strain_per_step},
      {"grain_count", derived.grain_count},     {"length_x", derived.length_x}};
  inputs["units"] =
      "lengths in d (mean diameter), times in t_i = d sqrt(rho/P), stresses in P, forces in P d^2";
  inputs["seed"] = params.seed;
  inputs["version"] = version_string;
  return inputs;
}

}  // namespace granmix::dem
