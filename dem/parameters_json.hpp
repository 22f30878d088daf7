#pragma once
// Shear-cell parameters as JSON (the resolved inputs written next to every output, and the form a
// TOML config is converted to). One table of keys drives reading, writing and validation messages.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "dem/parameters.hpp"

namespace granmix::dem {

// Every parameter key, in the order they are written.
std::vector<std::string> parameter_keys();

// Sets one parameter from a JSON value. Throws std::invalid_argument for an unknown key (listing the
// valid ones) or a value of the wrong type. Range checks are validate()'s job.
void set_parameter(ShearCellParameters& params, const std::string& key, const nlohmann::json& value);

// All parameters as a flat JSON object.
nlohmann::json to_json(const ShearCellParameters& params);
// Parameters from a flat JSON object (every key optional; unknown keys throw).
ShearCellParameters parameters_from_json(const nlohmann::json& object, ShearCellParameters base = {});

// The resolved inputs of a run: parameters, derived quantities, dimensionless groups, version.
nlohmann::json resolved_inputs(const ShearCellParameters& params);

}  // namespace granmix::dem
