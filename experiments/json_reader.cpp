#include "experiments/json_reader.h"

#include <cmath>

#include "core/errors.h"

namespace torsomorph {

using nlohmann::json;

void JsonReader::fail(const std::string& path, const std::string& problem) const { throw InputError(file_, path, problem); }

std::string JsonReader::join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string JsonReader::index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

json JsonReader::parse(const std::string& text) const {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // syntax errors and number overflow (JSON has no infinity)
    fail("", std::string("is not valid JSON (") + e.what() + ")");
  }
}

const json& JsonReader::object(const json& j, const std::string& path) const {
  if (!j.is_object()) fail(path, "must be an object");
  return j;
}

const json& JsonReader::array(const json& j, const std::string& path) const {
  if (!j.is_array()) fail(path, "must be an array");
  return j;
}

void JsonReader::only(const json& j, const std::string& path, std::initializer_list<const char*> allowed) const {
  object(j, path);
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) fail(join(path, it.key()), "unknown key");
  }
}

const json& JsonReader::required(const json& j, const std::string& key, const std::string& path) const {
  object(j, path);
  if (!j.contains(key)) fail(join(path, key), "is required but missing");
  return j.at(key);
}

double JsonReader::number(const json& j, const std::string& path) const {
  if (!j.is_number()) fail(path, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(path, "must be a finite number");
  return v;
}

double JsonReader::number(const json& j, const std::string& path, double lo, double hi) const {
  const double v = number(j, path);
  if (v < lo || v > hi) fail(path, "must be between " + std::to_string(lo) + " and " + std::to_string(hi));
  return v;
}

std::string JsonReader::text(const json& j, const std::string& path) const {
  if (!j.is_string()) fail(path, "must be a string");
  return j.get<std::string>();
}

bool JsonReader::boolean(const json& j, const std::string& path) const {
  if (!j.is_boolean()) fail(path, "must be true or false");
  return j.get<bool>();
}

Eigen::Vector3d JsonReader::vector3(const json& j, const std::string& path) const {
  if (!j.is_array() || j.size() != 3) fail(path, "must be three numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v(i) = number(j[static_cast<size_t>(i)], index(path, static_cast<size_t>(i)));
  return v;
}

}  // namespace torsomorph
