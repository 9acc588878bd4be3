// Checkpoints on disk: one HDF5 file holding a Checkpoint (solvers/checkpoint.hpp) exactly.
//
//   /                 attributes format = "hydrobench-checkpoint", version = 1
//   /reals/<name>     1-D IEEE_F64LE dataset            (Checkpoint::put(key, std::vector<double>))
//   /ints/<name>      1-D STD_I64LE dataset             (Checkpoint::put(key, std::vector<int64_t>))
//   /strings/<name>   1-D STD_U8LE dataset of the bytes (Checkpoint::put_string; any content, NULs too)
// Each dataset carries attributes "key" (the Checkpoint key; <name> is the key with '%' and '/'
// escaped as %25 / %2F, "%" for the empty key) and "fnv1a64" (FNV-1a hash of key and data bytes),
// so a damaged file is detected rather than silently loaded. Doubles are stored as they are:
// the round trip is bit-identical (NaN payloads and signed zeros included).
// Writes go to a temporary name in the same directory and are renamed into place (atomic).
#pragma once
#include <string>

#include "solvers/checkpoint.hpp"

namespace hb {

// Throws std::runtime_error on an I/O failure (nothing is left at `path` or beside it).
void write_checkpoint(const std::string& path, const Checkpoint& c);

// A missing, truncated, corrupted or foreign file throws ConfigError(path, entry, expectation).
// The returned Checkpoint has file = path (for its own error messages).
Checkpoint read_checkpoint(const std::string& path);

}  // namespace hb
