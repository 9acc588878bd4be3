// An in-memory checkpoint: named arrays and strings. Solvers put their full state here in save()
// and read it back in load(); harness/checkpoint_io writes it to one HDF5 file. Keeping the container
// free of HDF5 keeps the solvers independent of the file format.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "problems/vocabulary/errors.hpp"

namespace hb {

class Checkpoint {
 public:
  void put(const std::string& key, std::vector<double> v) { reals_[key] = std::move(v); }
  void put(const std::string& key, std::vector<std::int64_t> v) { ints_[key] = std::move(v); }
  void put_string(const std::string& key, std::string s) { strings_[key] = std::move(s); }
  void put_scalar(const std::string& key, double x) { reals_[key] = {x}; }
  void put_int(const std::string& key, std::int64_t x) { ints_[key] = {x}; }

  const std::vector<double>& reals(const std::string& key) const { return find(reals_, key); }
  const std::vector<std::int64_t>& ints(const std::string& key) const { return find(ints_, key); }
  const std::string& string(const std::string& key) const { return find(strings_, key); }
  double scalar(const std::string& key) const {
    const auto& v = reals(key);
    if (v.size() != 1) throw ConfigError(file, key, "one value");
    return v[0];
  }
  std::int64_t integer(const std::string& key) const {
    const auto& v = ints(key);
    if (v.size() != 1) throw ConfigError(file, key, "one value");
    return v[0];
  }
  // A step or event count: in [0, 2^62], so that adding to it cannot overflow (a crafted file).
  std::int64_t counter(const std::string& key) const {
    const std::int64_t x = integer(key);
    if (x < 0 || x > (std::int64_t(1) << 62)) throw ConfigError(file, key, "a count in [0, 2^62]");
    return x;
  }
  const std::vector<std::int64_t>& counters(const std::string& key) const {
    const auto& v = ints(key);
    for (auto x : v)
      if (x < 0 || x > (std::int64_t(1) << 62)) throw ConfigError(file, key, "counts in [0, 2^62]");
    return v;
  }
  bool has(const std::string& key) const { return reals_.count(key) || ints_.count(key) || strings_.count(key); }

  const std::map<std::string, std::vector<double>>& all_reals() const { return reals_; }
  const std::map<std::string, std::vector<std::int64_t>>& all_ints() const { return ints_; }
  const std::map<std::string, std::string>& all_strings() const { return strings_; }

  std::string file = "checkpoint";  // for error messages

 private:
  template <class M>
  const typename M::mapped_type& find(const M& m, const std::string& key) const {
    auto it = m.find(key);
    if (it == m.end()) throw ConfigError(file, key, "checkpoint entry missing (written by another solver or version?)");
    return it->second;
  }
  std::map<std::string, std::vector<double>> reals_;
  std::map<std::string, std::vector<std::int64_t>> ints_;
  std::map<std::string, std::string> strings_;
};

}  // namespace hb
