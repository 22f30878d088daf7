#pragma once
// Numbers in messages, law names and echoed command lines. With digits >= 17 (the default): the
// shortest text that reads back to the same double (0.05, not 0.050000000000000003); fewer digits:
// `digits` significant digits, no trailing zeros (ostream %g).
#include <charconv>
#include <sstream>
#include <string>

namespace granmix::common {

inline std::string format_number(double value, int digits = 17) {
  if (digits >= 17) {
    char text[32];
    const auto result = std::to_chars(text, text + sizeof text, value);  // shortest round trip
    return std::string(text, result.ptr);
  }
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace granmix::common
