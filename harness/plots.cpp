#include "harness/plots.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "harness/atomic_file.hpp"
#include "harness/spawn.hpp"

namespace hb {

namespace fs = std::filesystem;

Gnuplot find_gnuplot() {
  Gnuplot g;
  const char* env = std::getenv("HYDROBENCH_GNUPLOT");
  g.exe = env && *env ? env : "gnuplot";
  const std::string origin = env && *env ? " (HYDROBENCH_GNUPLOT=" + g.exe + ")" : " on PATH";
  std::string out;
  const int rc = run_capture({g.exe, "-e", "set terminal pngcairo"}, &out);
  if (rc == 0) {
    g.available = true;
    g.terminal = "pngcairo";
    return g;
  }
  if (rc > 0 && rc != 127 && run_capture({g.exe, "-e", "set terminal png"}, &out) == 0) {
    g.available = true;
    g.terminal = "png";
    return g;
  }
  g.why = rc > 0 && rc != 127 ? "gnuplot" + origin + " has neither the pngcairo nor the png terminal"
                              : "gnuplot not found" + origin + "; install Debian's gnuplot-nox to draw the figures";
  return g;
}

// Text from results files (labels, scene names) must stay text: inside single quotes gnuplot
// expands nothing (backquotes are expanded only in double quotes) and '' is a literal quote, so
// the only way out is a line break, which ends the command and lets the next line run, e.g. as
// a shell escape "!cmd". Control characters (CR, LF, NUL, ESC, DEL, ...) are therefore dropped.
std::string gp_text(const std::string& s) {
  std::string o;
  for (char c : s)
    if ((unsigned char)c >= 0x20 && c != 0x7f && c != '`')
      o += c;  // no backquote either: inert in '', but never needed
  return o;
}

std::string gp_quote(const std::string& s) {
  std::string o = "'";
  for (char c : gp_text(s)) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

std::string file_safe(const std::string& label) {
  std::string o;
  for (char c : label) {
    if (std::isalnum((unsigned char)c) || c == '_' || c == '-' || c == '.')
      o += c;
    else if (c == '=')
      o += '-';
    else if (c == ']')
      continue;
    else
      o += '_';
  }
  return o;
}

void write_columns(const std::string& path, const std::string& header, const std::vector<std::vector<double>>& cols) {
  std::string s = "# " + gp_text(header) + "\n";  // one comment line, whatever the labels hold
  const std::size_t n = cols.empty() ? 0 : cols[0].size();
  char buf[64];
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < cols.size(); ++c) {
      std::snprintf(buf, sizeof buf, c ? " %.9g" : "%.9g", i < cols[c].size() ? cols[c][i] : 0.0);
      s += buf;
    }
    s += '\n';
  }
  write_file_atomic(path, s);
}

PlotOutcome render_plot(const Gnuplot& g, const std::string& dir, const std::string& name, const std::string& body,
                        int width, int height) {
  const std::string terminal = g.available ? g.terminal : "pngcairo";
  std::ostringstream gp;
  gp << "# " << gp_text(name) << ".png: written by hydrobench report; to redraw it, run gnuplot " << gp_text(name)
     << ".gp in this folder\n";
  if (terminal == "pngcairo")
    gp << "set terminal pngcairo size " << width << "," << height << " noenhanced font ',10'\n";
  else
    gp << "set terminal png size " << width << "," << height << " noenhanced\n";
  gp << "set output " << gp_quote(name + ".png") << "\n" << body << "\nunset output\n";
  write_file_atomic((fs::path(dir) / (name + ".gp")).string(), gp.str());
  PlotOutcome r;
  if (!g.available) {
    r.why = g.why;
    return r;
  }
  const fs::path png = fs::path(dir) / (name + ".png");
  std::error_code ec;
  fs::remove(png, ec);
  std::string out;
  const std::string abs_dir = fs::absolute(dir).string();
  const int rc =
      run_capture({g.exe, "-e", "cd " + gp_quote(abs_dir), (fs::path(abs_dir) / (name + ".gp")).string()}, &out);
  if (rc != 0 || !fs::exists(png) || fs::file_size(png, ec) == 0) {
    r.why = "gnuplot failed (exit " + std::to_string(rc) + ")" + (out.empty() ? "" : ": " + out.substr(0, 300));
    return r;
  }
  r.drawn = true;
  return r;
}

}  // namespace hb
