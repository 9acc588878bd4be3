// The report as data: sections of paragraphs, tables and figures, rendered twice from the same
// model — report.md (GitHub-flavoured Markdown, figures referenced relatively) and a self-contained
// index.html (PNGs embedded as base64, so the file can be mailed or attached to a CI run alone).
#pragma once
#include <string>
#include <vector>

namespace hb {

struct DocTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string caption;
};

struct DocFigure {
  std::string png;  // path relative to the report directory
  std::string caption;
  bool missing = false;  // not drawn; `why` says why (gnuplot absent, no snapshot, ...)
  std::string why;
};

struct DocBlock {
  enum class Kind { paragraph, table, figure, list };
  Kind kind = Kind::paragraph;
  std::string text;                // paragraph
  std::vector<std::string> items;  // list
  DocTable table;
  std::vector<DocFigure> figures;  // a row of figures
};

struct DocSection {
  std::string title;
  std::vector<DocBlock> blocks;
  void paragraph(const std::string& t) { blocks.push_back({DocBlock::Kind::paragraph, t, {}, {}, {}}); }
  void list(const std::vector<std::string>& items) { blocks.push_back({DocBlock::Kind::list, "", items, {}, {}}); }
  void table(const DocTable& t) { blocks.push_back({DocBlock::Kind::table, "", {}, t, {}}); }
  void figures(const std::vector<DocFigure>& f) {
    if (!f.empty()) blocks.push_back({DocBlock::Kind::figure, "", {}, {}, f});
  }
};

struct Doc {
  std::string title;
  std::vector<std::string> header_lines;  // machine, compiler, commit, tier: the first lines
  std::vector<DocSection> sections;
};

std::string render_markdown(const Doc& doc);
// base_dir: where the PNG paths are relative to (read and embedded).
std::string render_html(const Doc& doc, const std::string& base_dir);

std::string base64_encode(const std::string& bytes);
std::string html_escape(const std::string& s);

}  // namespace hb
