#include "core/json_reader.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "core/errors.h"

namespace torsomorph {

using nlohmann::json;

void JsonReader::fail(const std::string& path, const std::string& problem) const { throw InputError(file_, path, problem); }

std::string JsonReader::join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

std::string JsonReader::index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string human_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

namespace {

// Keys seen in each open object and the path to it, for the duplicate-key check.
struct Scope {
  bool object = false;
  std::set<std::string> keys;
  std::string path;
  size_t next_index = 0;
  std::string pending_key;
};

}  // namespace

json JsonReader::parse(const std::string& text) const {
  std::vector<Scope> stack;
  std::string duplicate;
  // The path of the value that starts now inside the innermost scope.
  auto child_path = [&]() {
    if (stack.empty()) return std::string();
    Scope& s = stack.back();
    return s.object ? join(s.path, s.pending_key) : index(s.path, s.next_index);
  };
  auto value_done = [&]() {
    if (!stack.empty() && !stack.back().object) ++stack.back().next_index;
  };
  const json::parser_callback_t check = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        Scope s;
        s.object = event == json::parse_event_t::object_start;
        s.path = child_path();
        stack.push_back(std::move(s));
        break;
      }
      case json::parse_event_t::key: {
        Scope& s = stack.back();
        s.pending_key = parsed.get<std::string>();
        if (!s.keys.insert(s.pending_key).second && duplicate.empty()) duplicate = join(s.path, s.pending_key);
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack.pop_back();
        value_done();
        break;
      case json::parse_event_t::value:
        value_done();
        break;
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, check);
  } catch (const json::exception& e) {  // syntax errors and number overflow (JSON has no infinity)
    fail("", std::string("is not valid JSON (") + e.what() + ")");
  }
  if (!duplicate.empty()) fail(duplicate, "is given twice: each key may appear once in an object");
  return j;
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
  if (v < lo || v > hi) fail(path, "must be between " + human_number(lo) + " and " + human_number(hi) + ", got " + human_number(v));
  return v;
}

long JsonReader::integer(const json& j, const std::string& path, long lo, long hi) const {
  const double v = number(j, path);
  if (v != std::floor(v)) fail(path, "must be a whole number, got " + human_number(v));
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    fail(path, "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " + human_number(v));
  }
  return static_cast<long>(v);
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

Eigen::Vector3d JsonReader::vector3(const json& j, const std::string& path, double bound) const {
  const Eigen::Vector3d v = vector3(j, path);
  for (int i = 0; i < 3; ++i) number(j[static_cast<size_t>(i)], index(path, static_cast<size_t>(i)), -bound, bound);
  return v;
}

}  // namespace torsomorph
