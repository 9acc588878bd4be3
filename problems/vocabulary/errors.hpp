// The three kinds of failure of DESIGN.md's error policy.
//  - ConfigError: bad scene file, option or CLI argument. Exit status 2, nothing written.
//  - NumericalFailure: NaN/Inf, non-positive density/pressure/energy, time step below a floor.
//    Exit status 3; the results JSON records status "failed" with the text.
//  - IoError: an I/O or resource failure (disk full, unwritable directory, not enough memory, a
//    run directory in use). Exit status 4; the last good checkpoint stays intact.
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>

#include "problems/vocabulary/vec.hpp"

namespace hb {

class ConfigError : public std::runtime_error {
 public:
  // file: the scene file or "command line"; key: JSON-pointer-like path ("initial.left.rho");
  // expected: what a valid value looks like.
  ConfigError(std::string file, std::string key, std::string expected)
      : std::runtime_error(file + ": " + (key.empty() ? std::string("<root>") : key) + ": " + expected),
        file_(std::move(file)),
        key_(std::move(key)),
        expected_(std::move(expected)) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_, key_, expected_;
};

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FailureInfo {
  std::int64_t step = 0;
  double time = 0;
  std::int64_t element = -1;
  Vec3 position{0, 0, 0};
  std::string quantity;  // "density", "pressure", "internal_energy", "dt", "nan"...
  double value = 0;
};

class NumericalFailure : public std::runtime_error {
 public:
  explicit NumericalFailure(const FailureInfo& f);
  const FailureInfo& info() const { return info_; }

 private:
  FailureInfo info_;
};

}  // namespace hb
