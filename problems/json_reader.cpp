#include "problems/json_reader.hpp"

#include <cmath>
#include <sstream>

namespace hb {

namespace {
std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}
std::string range(double lo, double hi, bool lo_open) {
  if (lo <= -1e299 && hi >= 1e299) return "a finite number";
  if (hi >= 1e299) return std::string("a number ") + (lo_open ? "> " : ">= ") + fmt(lo);
  if (lo <= -1e299) return "a number <= " + fmt(hi);
  return std::string("a number in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]";
}
}  // namespace

JsonReader::JsonReader(const nlohmann::json& j, std::string file, std::string path)
    : j_(j), file_(std::move(file)), path_(std::move(path)) {
  if (!j_.is_object()) throw ConfigError(file_, path_, "expected a JSON object, got " + j_.dump());
}

bool JsonReader::has(const std::string& key) const { return j_.contains(key); }

void JsonReader::fail(const std::string& key, const std::string& expected) const {
  throw ConfigError(file_, path_of(key), expected);
}

const nlohmann::json& JsonReader::get(const std::string& key) {
  used_.insert(key);
  if (!j_.contains(key)) fail(key, "required key is missing");
  return j_.at(key);
}

const nlohmann::json& JsonReader::raw(const std::string& key) { return get(key); }

double JsonReader::real(const std::string& key, double lo, double hi, bool lo_open) {
  const auto& v = get(key);
  if (!v.is_number()) fail(key, "expected " + range(lo, hi, lo_open) + ", got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi || (lo_open && x == lo))
    fail(key, "expected " + range(lo, hi, lo_open) + ", got " + v.dump());
  return x;
}

double JsonReader::real_or(const std::string& key, double fallback, double lo, double hi, bool lo_open) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return real(key, lo, hi, lo_open);
}

long long JsonReader::integer(const std::string& key, long long lo, long long hi) {
  const auto& v = get(key);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi)
    fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
  return v.get<long long>();
}

long long JsonReader::integer_or(const std::string& key, long long fallback, long long lo, long long hi) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return integer(key, lo, hi);
}

std::string JsonReader::string(const std::string& key, const std::vector<std::string>& choices) {
  const auto& v = get(key);
  std::string all;
  for (auto& c : choices) all += (all.empty() ? "" : "|") + c;
  if (!v.is_string())
    fail(key, choices.empty() ? "expected a string, got " + v.dump() : "expected one of " + all + ", got " + v.dump());
  const auto s = v.get<std::string>();
  if (choices.empty()) return s;
  for (auto& c : choices)
    if (c == s) return s;
  fail(key, "expected one of " + all + ", got \"" + s + "\"");
}

std::string JsonReader::string_or(const std::string& key, const std::string& fallback,
                                  const std::vector<std::string>& choices) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return string(key, choices);
}

bool JsonReader::boolean_or(const std::string& key, bool fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  const auto& v = get(key);
  if (!v.is_boolean()) fail(key, "expected true or false, got " + v.dump());
  return v.get<bool>();
}

Vec3 JsonReader::vec(const std::string& key, int dim, double fallback_component) {
  const auto& v = get(key);
  if (!v.is_array() || (int)v.size() != dim)
    fail(key, "expected an array of " + std::to_string(dim) + " numbers (one per dimension), got " + v.dump());
  Vec3 r{fallback_component, fallback_component, fallback_component};
  for (int d = 0; d < dim; ++d) {
    if (!v[d].is_number() || !std::isfinite(v[d].get<double>()))
      fail(key + "[" + std::to_string(d) + "]", "expected a finite number, got " + v[d].dump());
    r[d] = v[d].get<double>();
  }
  for (int d = dim; d < 3; ++d) r[d] = fallback_component;
  return r;
}

Vec3 JsonReader::vec_or(const std::string& key, int dim, const Vec3& fallback) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return vec(key, dim);
}

Primitive JsonReader::state(const std::string& key, int dim) {
  JsonReader s = child(key);
  Primitive w;
  w.rho = s.real("rho", 0, 1e300, true);
  w.v = s.vec_or("v", dim, {0, 0, 0});
  w.P = s.real("P", 0, 1e300, true);
  s.finish();
  return w;
}

JsonReader JsonReader::child(const std::string& key) { return JsonReader(get(key), file_, path_of(key)); }

void JsonReader::finish() const {
  for (auto& [k, v] : j_.items())
    if (!used_.count(k)) throw ConfigError(file_, path_of(k), "unknown key (misspelt? see `hydrobench list`)");
}

}  // namespace hb
