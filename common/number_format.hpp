#pragma once
// Numbers in messages and law names: `digits` significant digits, no trailing zeros (ostream %g).
#include <sstream>
#include <string>

namespace granmix::common {

inline std::string format_number(double value, int digits = 17) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace granmix::common
