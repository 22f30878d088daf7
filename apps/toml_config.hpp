#pragma once
// A TOML config (a flat table of parameter keys, e.g. those of dem/parameters_json.cpp) as a flat JSON
// object, so one reader (parameters_from_json) validates configs and the inputs.json of a resumed run.
// Header-only: used by cmd_shear.cpp and by the config fuzz target (fuzz/fuzz_shear_config.cpp).
#include <fmt/core.h>
#include <toml++/toml.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granmix::apps {

// Parses TOML text; `source` names it in messages (the file path). Throws std::invalid_argument naming
// the line of a syntax error, or a key whose value is not a number, string or boolean.
inline nlohmann::json toml_config_to_json(std::string_view text, const std::string& source) {
  // Keys and values are ASCII. toml++ 3.3 (Debian 12) reaches TOML_UNREACHABLE, undefined behaviour,
  // on some non-ASCII input (found by fuzz/fuzz_shear_config), so such bytes never reach it.
  for (std::size_t i = 0, line = 1; i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
    if (static_cast<unsigned char>(text[i]) >= 0x80)
      throw std::invalid_argument(fmt::format("--config: {} line {}: non-ASCII character; a config is ASCII", source, line));
  }
  toml::table table;
  try {
    table = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(
        fmt::format("--config: {} line {}: {}", source, e.source().begin.line, std::string(e.description())));
  }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    if (auto v = node.as_integer()) out[name] = v->get();
    else if (auto d = node.as_floating_point()) out[name] = d->get();
    else if (auto s = node.as_string()) out[name] = s->get();
    else if (auto b = node.as_boolean()) out[name] = b->get();
    else throw std::invalid_argument("--config: key '" + name + "' must be a number or a string");
  }
  return out;
}

}  // namespace granmix::apps
