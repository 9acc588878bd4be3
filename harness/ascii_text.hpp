// Text in HDF5 attributes as fixed-length ASCII (harness/snapshot_io.hpp): the escaping that keeps
// any UTF-8 text of a scene (its description, sources with accents or Greek letters) readable by every
// HDF5 reader, and its inverse.
#pragma once
#include <string>

namespace hb {

// ASCII only: '\' -> "\\", code points >= 0x80 -> \uXXXX (UTF-16 surrogate pairs beyond the BMP).
std::string escape_ascii(const std::string& s);
// The inverse; a malformed escape is kept as it is.
std::string unescape_ascii(const std::string& s);

}  // namespace hb
