#pragma once
// One table per enum: the names it has on the command line and in files, from which parsing, printing
// and the "valid values" of messages and help texts are all derived (so they cannot disagree).
//   inline constexpr common::EnumName<Colour> colour_names[] = {{Colour::red, "red"}, {Colour::blue,
//   "blue"}}; parse_enum(colour_names, "colour", text)  ->  Colour, or std::invalid_argument
//     "colour = 'green' is invalid; valid values: red, blue"
//   enum_name(colour_names, Colour::red)      ->  "red"
//   enum_valid_values(colour_names)           ->  "red, blue"
#include <span>
#include <stdexcept>
#include <string>

namespace granmix::common {

template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

template <class Enum>
std::string enum_valid_values(std::span<const EnumName<Enum>> table, const char* separator = ", ") {
  std::string out;
  for (const auto& entry : table) out += (out.empty() ? "" : separator) + std::string(entry.name);
  return out;
}

// `key`: how the user spelled the parameter (a flag or a file key), named in the error.
template <class Enum>
Enum parse_enum(std::span<const EnumName<Enum>> table, const std::string& key, const std::string& text) {
  for (const auto& entry : table)
    if (text == entry.name) return entry.value;
  throw std::invalid_argument(key + " = '" + text +
                              "' is invalid; valid values: " + enum_valid_values(table));
}

template <class Enum>
const char* enum_name(std::span<const EnumName<Enum>> table, Enum value) {
  for (const auto& entry : table)
    if (entry.value == value) return entry.name;
  throw std::logic_error("an enum value without a name in its table");
}

}  // namespace granmix::common
