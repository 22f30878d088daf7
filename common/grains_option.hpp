#pragma once
// "NXxNY" grain counts, as given to --grains by shear, calibrate, predict and demo and kept in a
// calibration sweep's sweep.json.
#include <regex>
#include <stdexcept>
#include <string>
#include <utility>

namespace granmix::common {

inline std::pair<int, int> parse_grains(const std::string& text) {
  static const std::regex pattern(R"((\d{1,6})x(\d{1,6}))");
  std::smatch match;
  if (!std::regex_match(text, match, pattern))
    throw std::invalid_argument("--grains = '" + text + "' is malformed; expected NXxNY, e.g. 40x40, each >= 4");
  return {std::stoi(match[1]), std::stoi(match[2])};
}

}  // namespace granmix::common
