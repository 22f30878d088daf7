#pragma once
// "NXxNY" grain counts, as given to --grains by shear, calibrate, predict and demo and kept in a
// calibration sweep's sweep.json.
#include <cctype>
#include <stdexcept>
#include <string>
#include <utility>

namespace granmix::common {

// Two runs of 1 to 6 decimal digits joined by 'x' (no regex: std::regex is heavy to compile and GCC 12
// warns inside it under the sanitizers).
inline std::pair<int, int> parse_grains(const std::string& text) {
  const auto digits = [](const std::string& part) {
    if (part.empty() || part.size() > 6) return false;
    for (unsigned char c : part)
      if (!std::isdigit(c)) return false;
    return true;
  };
  const auto x = text.find('x');
  const std::string nx = x == std::string::npos ? "" : text.substr(0, x);
  const std::string ny = x == std::string::npos ? "" : text.substr(x + 1);
  if (!digits(nx) || !digits(ny))
    throw std::invalid_argument("--grains = '" + text + "' is malformed; expected NXxNY, e.g. 40x40, each >= 4");
  return {std::stoi(nx), std::stoi(ny)};
}

}  // namespace granmix::common
