// Every JSON text hydrobench reads (scene files, --set and --opt values, checkpoints' embedded
// scenes, results and baseline files, suites) goes through here, so that all of them refuse the
// same things with a ConfigError naming the file: malformed text, numbers beyond double range
// (1e400), invalid UTF-8, and values nested deeper than kMaxJsonDepth. The depth is refused while
// parsing (nlohmann's parser callback sees every depth), because the parser itself is iterative
// but the steps after it (merging a parent scene, flattening parameters, dumping) recurse, and a
// value nested 100 000 deep overflowed the stack there.
#pragma once
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

namespace hb {

constexpr int kMaxJsonDepth = 256;

// `origin` names the text in errors: a file path, or "command line" for --set / --opt values
// (then `key` is the flag's key path). comments: accept // and /* */ (scene files).
nlohmann::json parse_json_text(const std::string& text, const std::string& origin, const std::string& key = "",
                               bool comments = false);
nlohmann::json parse_json_stream(std::istream& in, const std::string& origin, bool comments = false);

// A --set / --opt value: JSON if it parses as JSON, else the bare word as a string
// (`--set boundary.0=outflow`). A value that starts with '[' or '{' must be valid JSON (within the
// depth limit): a broken array is a typo, not a string.
nlohmann::json parse_value_text(const std::string& text, const std::string& origin, const std::string& key);

// Reads and parses a file: a missing file, a directory or an unreadable file is a ConfigError
// naming it, as is anything parse_json_text refuses.
nlohmann::json read_json_file(const std::string& path, bool comments = false);

// True when `s` is valid UTF-8 (what nlohmann::json::dump needs of every string it writes).
bool valid_utf8(const std::string& s);

}  // namespace hb
