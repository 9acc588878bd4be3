// gnuplot for the report's PNGs. Every figure is a data file plus a .gp script kept beside the PNG,
// so a user can restyle it with `cd figures && gnuplot NAME.gp`. gnuplot is found on PATH, or
// taken from $HYDROBENCH_GNUPLOT (a path or a name; a non-existent one is how tests exercise the
// missing-gnuplot path). pngcairo is used when the build of gnuplot has it, the libgd png
// terminal otherwise. Without gnuplot the data and scripts are still written and the figure is
// reported missing with the reason.
#pragma once
#include <string>
#include <vector>

namespace hb {

struct Gnuplot {
  bool available = false;
  std::string exe;       // what is run
  std::string terminal;  // "pngcairo" or "png"
  std::string why;       // why not available
};

Gnuplot find_gnuplot();

struct PlotOutcome {
  bool drawn = false;
  std::string why;  // when not drawn
};

// Writes <dir>/<name>.gp = terminal + output + `body`, and runs it with <dir> as the working
// directory (data files are referenced by bare names). The PNG is <dir>/<name>.png.
PlotOutcome render_plot(const Gnuplot& g, const std::string& dir, const std::string& name, const std::string& body,
                        int width = 900, int height = 650);

// Helpers for scripts and data.
std::string gp_quote(const std::string& s);       // a gnuplot single-quoted string (control characters dropped)
std::string gp_text(const std::string& s);        // `s` without control characters (one script line)
std::string file_safe(const std::string& label);  // "cartesian[order=1]" -> "cartesian_order-1"
void write_columns(const std::string& path, const std::string& header, const std::vector<std::vector<double>>& columns);

}  // namespace hb
