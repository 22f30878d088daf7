// libFuzzer target: a `granmix shear --config` TOML file → flat JSON (apps/toml_config.hpp) →
// ShearCellParameters (dem/parameters_json.hpp) → validate(). The contract under test: any input is
// either accepted or refused with std::invalid_argument (the CLI's exit code 2); anything else (another
// exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "apps/toml_config.hpp"
#include "dem/parameters.hpp"
#include "dem/parameters_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto object = granmix::apps::toml_config_to_json(text, "fuzz.toml");
    const auto params = granmix::dem::parameters_from_json(object);
    params.validate();
    // Valid parameters must give a usable time step and strain per step (what the run divides by).
    const auto derived = granmix::dem::derive(params);
    if (!(derived.time_step > 0.0) || !(derived.strain_per_step > 0.0)) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
