#pragma once
// Reading keys of a JSON file with one-line errors that name the file and the key path, e.g.
//   "run/summary.json: key 'inputs.box.Ly' is missing"
//   "closure.json: key 'alpha.a1' must be a number, got \"x\""
// (std::invalid_argument: a bad input file is bad input, exit 2). Header-only; nlohmann::json stays out
// of the other public headers.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "common/output_dir.hpp"

namespace granmix::common {

// The parsed file; throws for a missing file, a directory or invalid JSON.
inline nlohmann::json parse_json_file(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument(path.string() + ": file does not exist");
  if (std::filesystem::is_directory(path))
    throw std::invalid_argument(path.string() + ": is a directory, not a JSON file");
  try {
    return nlohmann::json::parse(read_text_file(path));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path.string() + ": not valid JSON: " + e.what());
  }
}

struct JsonReader {
  std::filesystem::path file;

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw std::invalid_argument(file.string() + ": key '" + key + "' " + why);
  }
  const nlohmann::json& child(const nlohmann::json& node, const std::string& parent,
                              const std::string& key) const {
    if (!node.is_object() || !node.contains(key))
      fail(parent.empty() ? key : parent + "." + key, "is missing");
    return node.at(key);
  }
  double finite(const nlohmann::json& node, const std::string& parent, const std::string& key) const {
    const nlohmann::json& value = child(node, parent, key);
    const std::string name = parent.empty() ? key : parent + "." + key;
    if (!value.is_number()) fail(name, "must be a number, got " + value.dump());
    const double v = value.get<double>();
    if (!std::isfinite(v)) fail(name, "is not finite");
    return v;
  }
  int integer(const nlohmann::json& node, const std::string& parent, const std::string& key) const {
    const nlohmann::json& value = child(node, parent, key);
    if (!value.is_number_integer()) fail(parent + "." + key, "must be an integer, got " + value.dump());
    return value.get<int>();
  }
  bool boolean(const nlohmann::json& node, const std::string& parent, const std::string& key) const {
    const nlohmann::json& value = child(node, parent, key);
    if (!value.is_boolean()) fail(parent + "." + key, "must be true or false, got " + value.dump());
    return value.get<bool>();
  }
};

}  // namespace granmix::common
