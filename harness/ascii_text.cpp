#include "harness/ascii_text.hpp"

#include <cstdint>

namespace hb {

namespace {
void append_utf8(std::string& r, std::uint32_t cp) {
  if (cp < 0x80) {
    r += char(cp);
  } else if (cp < 0x800) {
    r += char(0xC0 | (cp >> 6));
    r += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    r += char(0xE0 | (cp >> 12));
    r += char(0x80 | ((cp >> 6) & 0x3F));
    r += char(0x80 | (cp & 0x3F));
  } else {
    r += char(0xF0 | (cp >> 18));
    r += char(0x80 | ((cp >> 12) & 0x3F));
    r += char(0x80 | ((cp >> 6) & 0x3F));
    r += char(0x80 | (cp & 0x3F));
  }
}

}  // namespace

// ASCII only: '\' -> "\\", code points >= 0x80 -> \uXXXX (UTF-16 surrogate pairs beyond the BMP).
std::string escape_ascii(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  char buf[16];
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = (unsigned char)s[i];
    if (c == '\\') {
      r += "\\\\";
      ++i;
      continue;
    }
    if (c < 0x80) {
      r += char(c);
      ++i;
      continue;
    }
    std::uint32_t cp = 0;
    int len = 0;
    if ((c & 0xE0) == 0xC0)
      cp = c & 0x1F, len = 2;
    else if ((c & 0xF0) == 0xE0)
      cp = c & 0x0F, len = 3;
    else if ((c & 0xF8) == 0xF0)
      cp = c & 0x07, len = 4;
    if (len == 0 || i + len > s.size()) {  // not UTF-8: keep the byte value visible
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
      r += buf;
      ++i;
      continue;
    }
    for (int k = 1; k < len; ++k) cp = (cp << 6) | ((unsigned char)s[i + k] & 0x3F);
    i += len;
    auto put = [&](std::uint32_t u) {
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(u));
      r += buf;
    };
    if (cp >= 0x10000) {
      cp -= 0x10000;
      put(0xD800 + (cp >> 10));
      put(0xDC00 + (cp & 0x3FF));
    } else {
      put(cp);
    }
  }
  return r;
}

std::string unescape_ascii(const std::string& s) {
  std::string r;
  r.reserve(s.size());
  auto hex4 = [&](std::size_t at, std::uint32_t& v) {
    if (at + 4 > s.size()) return false;
    v = 0;
    for (std::size_t k = at; k < at + 4; ++k) {
      const char c = s[k];
      v <<= 4;
      if (c >= '0' && c <= '9')
        v |= std::uint32_t(c - '0');
      else if (c >= 'a' && c <= 'f')
        v |= std::uint32_t(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F')
        v |= std::uint32_t(c - 'A' + 10);
      else
        return false;
    }
    return true;
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '\\' || i + 1 >= s.size()) {
      r += s[i];
      continue;
    }
    if (s[i + 1] == '\\') {
      r += '\\';
      ++i;
      continue;
    }
    std::uint32_t u = 0;
    if (s[i + 1] == 'u' && hex4(i + 2, u)) {
      i += 5;
      std::uint32_t lo = 0;
      if (u >= 0xD800 && u < 0xDC00 && i + 6 < s.size() && s[i + 1] == '\\' && s[i + 2] == 'u' && hex4(i + 3, lo) &&
          lo >= 0xDC00 && lo < 0xE000) {
        u = 0x10000 + ((u - 0xD800) << 10) + (lo - 0xDC00);
        i += 6;
      }
      append_utf8(r, u);
      continue;
    }
    r += s[i];
  }
  return r;
}

}  // namespace hb
