#include "harness/report_doc.hpp"

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace hb {

std::string base64_encode(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8 | (unsigned char)in[i + 2];
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += t[v >> 6 & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16;
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (unsigned char)in[i] << 16 | (unsigned char)in[i + 1] << 8;
    out += t[v >> 18 & 63];
    out += t[v >> 12 & 63];
    out += t[v >> 6 & 63];
    out += '=';
  }
  return out;
}

namespace {

// Appends the entity of c when c is '&', '<', '>' (or '"' with `quote`); false for any other c.
bool append_entity(std::string& o, char c, bool quote) {
  switch (c) {
    case '&':
      o += "&amp;";
      return true;
    case '<':
      o += "&lt;";
      return true;
    case '>':
      o += "&gt;";
      return true;
    case '"':
      if (!quote) return false;
      o += "&quot;";
      return true;
    default:
      return false;
  }
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s)
    if (!append_entity(o, c, true)) o += c;
  return o;
}

namespace {

// Markdown passes raw HTML through, so text that may come from a results file (labels, scene
// names, error messages) has '<', '>' and '&' written as entities, and control characters (a line
// break would start a new block: a heading, a list, an HTML block) as spaces. The harness' own
// `code` spans keep their backquotes.
std::string md_inline(const std::string& s) {
  std::string o;
  for (char c : s)
    if (!append_entity(o, c, false)) o += (unsigned char)c < 0x20 || c == 0x7f ? ' ' : c;
  return o;
}

std::string md_cell(const std::string& s) {
  std::string o;
  for (char c : md_inline(s)) {
    if (c == '|')
      o += "\\|";
    else
      o += c;
  }
  return o.empty() ? " " : o;
}

// `code` spans become <code>; everything else is escaped text.
std::string html_inline(const std::string& s) {
  std::string o;
  bool code = false;
  std::string cur;
  for (char c : s) {
    if (c == '`') {
      o += code ? "<code>" + html_escape(cur) + "</code>" : html_escape(cur);
      cur.clear();
      code = !code;
    } else {
      cur += c;
    }
  }
  o += code ? "`" + html_escape(cur) : html_escape(cur);
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string render_markdown(const Doc& doc) {
  std::ostringstream o;
  o << "# " << md_inline(doc.title) << "\n\n";
  for (auto& l : doc.header_lines) o << md_inline(l) << "  \n";
  o << "\n";
  for (auto& sec : doc.sections) {
    o << "## " << md_inline(sec.title) << "\n\n";
    for (auto& b : sec.blocks) {
      switch (b.kind) {
        case DocBlock::Kind::paragraph:
          o << md_inline(b.text) << "\n\n";
          break;
        case DocBlock::Kind::list:
          for (auto& i : b.items) o << "- " << md_inline(i) << "\n";
          o << "\n";
          break;
        case DocBlock::Kind::table: {
          const auto& t = b.table;
          if (!t.caption.empty()) o << md_inline(t.caption) << "\n\n";
          if (t.header.empty()) break;
          o << "|";
          for (auto& h : t.header) o << " " << md_cell(h) << " |";
          o << "\n|";
          for (std::size_t i = 0; i < t.header.size(); ++i) o << (i == 0 ? "---|" : "---:|");
          o << "\n";
          for (auto& r : t.rows) {
            o << "|";
            for (std::size_t i = 0; i < t.header.size(); ++i) o << " " << md_cell(i < r.size() ? r[i] : "") << " |";
            o << "\n";
          }
          o << "\n";
          break;
        }
        case DocBlock::Kind::figure:
          for (auto& f : b.figures) {
            if (f.missing)
              o << "*Figure not drawn: " << md_inline(f.caption) << " — " << md_inline(f.why) << "*\n\n";
            else
              o << "![" << md_inline(f.caption) << "](" << md_inline(f.png) << ")  \n*" << md_inline(f.caption)
                << "*\n\n";
          }
          break;
      }
    }
  }
  return o.str();
}

namespace {

// "0.0123", "-4.5e-08", "1.2x", "≤ 3.4", "~5", "—", "" and "n/a" read as numbers (or gaps) in a column.
bool numeric_cell(const std::string& c) {
  if (c.empty() || c == "—" || c == "·" || c == "n/a") return true;
  const std::string_view v(c);
  std::size_t i = 0;
  for (const std::string_view pre : {std::string_view("≤ "), std::string_view("~"), std::string_view("> ")})
    if (v.substr(0, pre.size()) == pre) i = pre.size();
  bool digit = false;
  for (; i < c.size(); ++i) {
    const char ch = c[i];
    if (std::isdigit((unsigned char)ch))
      digit = true;
    else if (!(ch == '.' || ch == '-' || ch == '+' || ch == 'e' || ch == 'x' || ch == '%' || ch == ' ' || ch == '/'))
      return false;
  }
  return digit;
}

// "Global vs individual time steps" -> "global-vs-individual-time-steps": a section's link target.
std::string anchor(const std::string& title) {
  std::string a;
  for (unsigned char ch : title) {
    if (std::isalnum(ch))
      a += char(std::tolower(ch));
    else if (!a.empty() && a.back() != '-')
      a += '-';
  }
  while (!a.empty() && a.back() == '-') a.pop_back();
  return a;
}

}  // namespace

std::string render_html(const Doc& doc, const std::string& base_dir) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << html_escape(doc.title)
    << "</title>\n"
    // The page uses the width: figures two a row at 1920 px, one at 800 px; a wide table scrolls in
    // its own box instead of widening the page; text columns left-aligned, numbers right-aligned.
    << "<style>body{font-family:sans-serif;margin:1em 2em;color:#222}"
       "p,li,figcaption,.hdr{overflow-wrap:anywhere;max-width:110em}"
       ".tw{overflow-x:auto;max-width:100%;margin:0.5em 0 1.5em}"
       "table{border-collapse:collapse;font-size:13px;width:max-content}"
       "th,td{border:1px solid #bbb;padding:2px 6px;text-align:left;vertical-align:top;max-width:40em}"
       "th{background:#eee}"
       "td.num{text-align:right;white-space:nowrap}"
       ".figs{display:grid;grid-template-columns:repeat(auto-fill,minmax(min(100%,820px),1fr));gap:1em;"
       "margin:0.5em 0 1.5em}"
       "figure{margin:0;min-width:0}figure img{width:100%;height:auto;display:block}"
       "figcaption{font-size:12px}.missing{color:#a00}"
       ".hdr{font-family:monospace;font-size:13px}</style></head><body>\n";
  o << "<h1>" << html_escape(doc.title) << "</h1>\n<div class=\"hdr\">\n";
  for (auto& l : doc.header_lines) o << html_inline(l) << "<br>\n";
  o << "</div>\n";
  for (auto& sec : doc.sections) {
    o << "<h2 id=\"" << anchor(sec.title) << "\">" << html_escape(sec.title) << "</h2>\n";
    for (auto& b : sec.blocks) {
      switch (b.kind) {
        case DocBlock::Kind::paragraph:
          o << "<p>" << html_inline(b.text) << "</p>\n";
          break;
        case DocBlock::Kind::list:
          // a long list (the runs a budget skipped) folded, so it does not push the tables off the page
          if (b.items.size() > 12) o << "<details><summary>" << b.items.size() << " entries</summary>\n";
          o << "<ul>\n";
          for (auto& i : b.items) o << "<li>" << html_inline(i) << "</li>\n";
          o << "</ul>\n";
          if (b.items.size() > 12) o << "</details>\n";
          break;
        case DocBlock::Kind::table: {
          const auto& t = b.table;
          if (!t.caption.empty()) o << "<p>" << html_inline(t.caption) << "</p>\n";
          if (t.header.empty()) break;
          // a column of numbers (and gaps) is right-aligned; any other column is text
          std::vector<bool> numeric(t.header.size(), true);
          for (auto& r : t.rows)
            for (std::size_t i = 0; i < t.header.size(); ++i)
              if (i < r.size() && !numeric_cell(r[i])) numeric[i] = false;
          o << "<div class=\"tw\"><table><tr>";
          for (auto& h : t.header) o << "<th>" << html_inline(h) << "</th>";
          o << "</tr>\n";
          for (auto& r : t.rows) {
            o << "<tr>";
            for (std::size_t i = 0; i < t.header.size(); ++i)
              o << (numeric[i] ? "<td class=\"num\">" : "<td>") << html_inline(i < r.size() ? r[i] : "") << "</td>";
            o << "</tr>\n";
          }
          o << "</table></div>\n";
          break;
        }
        case DocBlock::Kind::figure:
          o << "<div class=\"figs\">\n";
          for (auto& f : b.figures) {
            if (f.missing) {
              o << "<p class=\"missing\">Figure not drawn: " << html_inline(f.caption) << " — " << html_inline(f.why)
                << "</p>\n";
              continue;
            }
            const std::string bytes = slurp((std::filesystem::path(base_dir) / f.png).string());
            o << "<figure><img alt=\"" << html_escape(f.caption) << "\" src=\"";
            if (bytes.empty())
              o << html_escape(f.png);  // fall back to the relative file
            else
              o << "data:image/png;base64," << base64_encode(bytes);
            o << "\"><figcaption>" << html_inline(f.caption) << "</figcaption></figure>\n";
          }
          o << "</div>\n";
          break;
      }
    }
  }
  o << "</body></html>\n";
  return o.str();
}

}  // namespace hb
