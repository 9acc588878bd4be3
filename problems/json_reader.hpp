// Reading validated values out of a JSON scene with the key path in every error message, and
// reporting keys nobody read (a misspelt key is an error, not a silent default).
#pragma once
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "problems/vocabulary/errors.hpp"
#include "problems/vocabulary/state.hpp"

namespace hb {

class JsonReader {
 public:
  JsonReader(const nlohmann::json& j, std::string file, std::string path = "");
  bool has(const std::string& key) const;
  // Numbers: finite, within [lo, hi] (or (lo, hi] with lo_open).
  double real(const std::string& key, double lo = -1e300, double hi = 1e300, bool lo_open = false);
  double real_or(const std::string& key, double fallback, double lo = -1e300, double hi = 1e300, bool lo_open = false);
  long long integer(const std::string& key, long long lo, long long hi);
  long long integer_or(const std::string& key, long long fallback, long long lo, long long hi);
  std::string string(const std::string& key, const std::vector<std::string>& choices = {});
  std::string string_or(const std::string& key, const std::string& fallback,
                        const std::vector<std::string>& choices = {});
  bool boolean_or(const std::string& key, bool fallback);
  // A vector of exactly `dim` numbers (shorter inputs are an error; extra components too).
  Vec3 vec(const std::string& key, int dim, double fallback_component = 0);
  Vec3 vec_or(const std::string& key, int dim, const Vec3& fallback);
  // {"rho": .., "v": [..], "P": ..} with rho > 0, P >= 0 (P > 0 unless allow_zero_pressure).
  Primitive state(const std::string& key, int dim);
  JsonReader child(const std::string& key);
  const nlohmann::json& raw(const std::string& key);
  // Throws ConfigError for the first key present in the object that no call above read.
  void finish() const;
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;
  std::string path_of(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }

 private:
  const nlohmann::json& get(const std::string& key);
  const nlohmann::json& j_;
  std::string file_, path_;
  mutable std::set<std::string> used_;
};

}  // namespace hb
