#include "problems/json_text.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace {

using json = nlohmann::json;

struct TooDeep {};

json parse_any(auto&& input, const std::string& origin, const std::string& key, bool comments) {
  const json::parser_callback_t depth_guard = [](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth) throw TooDeep{};
    return true;
  };
  try {
    return json::parse(input, depth_guard, /*allow_exceptions=*/true, comments);
  } catch (const TooDeep&) {
    throw ConfigError(origin, key, "JSON nested at most " + std::to_string(kMaxJsonDepth) + " levels deep");
  } catch (const json::exception& e) {
    std::string what = e.what();
    // nlohmann's own prefix ("[json.exception.parse_error.101] ") says nothing to a user.
    if (const auto close = what.find("] "); what.rfind("[json.exception.", 0) == 0 && close != std::string::npos)
      what = what.substr(close + 2);
    throw ConfigError(origin, key, "valid JSON (" + what + ")");
  }
}

}  // namespace

json parse_json_text(const std::string& text, const std::string& origin, const std::string& key, bool comments) {
  return parse_any(text, origin, key, comments);
}

json parse_json_stream(std::istream& in, const std::string& origin, bool comments) {
  return parse_any(in, origin, "", comments);
}

json parse_value_text(const std::string& text, const std::string& origin, const std::string& key) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{'))
    return parse_any(text, origin, key, false);
  try {
    return parse_any(text, origin, key, false);
  } catch (const ConfigError&) {
    return text;
  }
}

json read_json_file(const std::string& path, bool comments) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ConfigError(path, "", "a JSON file, found a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "", "a readable JSON file (cannot open it)");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw ConfigError(path, "", "a readable JSON file (read error)");
  return parse_json_text(s.str(), path, "", comments);
}

bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    const unsigned char c = (unsigned char)s[i];
    int len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07;
    } else {
      return false;
    }
    if (i + len > n) return false;
    for (int k = 1; k < len; ++k) {
      const unsigned char d = (unsigned char)s[i + k];
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    // overlong forms, surrogates and code points beyond U+10FFFF are not UTF-8
    if ((len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000) || cp > 0x10FFFF ||
        (cp >= 0xD800 && cp < 0xE000))
      return false;
    i += len;
  }
  return true;
}

}  // namespace hb
