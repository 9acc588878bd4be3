// The report as a reader sees it (issue 24 item 6): index.html rendered by headless Chromium
// (Debian's chromium, --no-sandbox as root) at 1920 and 800 px wide. Every image decodes
// (naturalWidth > 0), nothing but a wide table's own scroll box extends past the window, the figures
// sit two a row at 1920 px and one at 800 px; and every figure's gnuplot script labels both axes in
// words. chromium missing is a failure (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "harness/report.hpp"
#include "harness/sweep.hpp"
#include "test_util.hpp"

using namespace hb;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Appended to a copy of index.html: what the page looks like once loaded, as JSON in a <pre>.
const char* kCheck = R"(<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const grids = [...document.querySelectorAll('.figs')].filter(g => g.querySelectorAll('figure').length >= 2);
  const lefts = grids.length ? new Set([...grids[0].querySelectorAll('figure')].map(
      f => Math.round(f.getBoundingClientRect().left))) : new Set();
  const wide = [...document.body.querySelectorAll('*')].filter(
      e => e.getBoundingClientRect().right > window.innerWidth + 1 && !e.closest('.tw')).map(e => e.tagName);
  const r = {images: imgs.length, broken: imgs.filter(i => !(i.naturalWidth > 0)).length,
             scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
             grids: grids.length, columns: lefts.size, wide: wide.slice(0, 5)};
  const pre = document.createElement('pre');
  pre.id = 'hb-check';
  pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
});
</script></body>)";

json render(const fs::path& page, int width, const fs::path& dir) {
  const fs::path dom = dir / ("dom_" + std::to_string(width) + ".html");
  const std::string cmd =
      "timeout 300 chromium --headless --no-sandbox --disable-gpu --window-size=" + std::to_string(width) +
      ",1080 --virtual-time-budget=10000 --dump-dom file://" + page.string() + " > " + dom.string() + " 2> " +
      (dir / "chromium.log").string();
  EXPECT_EQ(sh(cmd), 0) << cmd << "\n" << test::slurp(dir / "chromium.log");
  const std::string d = test::slurp(dom);
  const std::string tag = "<pre id=\"hb-check\">";
  const auto a = d.find(tag);
  if (a == std::string::npos) {
    ADD_FAILURE() << "no check result in the rendered page at " << width << " px";
    return json::object();
  }
  const auto b = d.find("</pre>", a);
  std::string text = d.substr(a + tag.size(), b - a - tag.size());
  for (auto [from, to] : {std::pair<std::string, std::string>{"&quot;", "\""}, {"&amp;", "&"}})
    for (std::size_t p = text.find(from); p != std::string::npos; p = text.find(from, p))
      text.replace(p, from.size(), to);
  return json::parse(text);
}

}  // namespace

TEST(ReportInABrowser, EveryImageLoadsNothingOverflowsAndFiguresUseTheWidth) {
  // a required dependency (scripts/install-deps.sh installs it): missing is a failure, not a skip
  if (sh("command -v chromium > /dev/null 2>&1") != 0) FAIL() << "chromium not installed (apt-get install chromium)";
  const fs::path dir = test::fresh_dir("browser") / "sweep";
  SweepOptions o;
  o.tier = "quick";
  o.scenes = {"sod", "gresho", "sedov_2d", "kelvin_helmholtz", "blob_2d"};
  o.solvers = {"cartesian", "mfm", "mfm[timestep=individual]", "exact"};
  o.n = 16;
  o.ladder_override = true;
  o.ladder = {16, 24};
  o.out = dir.string();
  o.exe = test::hydrobench();
  o.quiet = true;
  std::ostringstream log;
  run_sweep(o, log);
  const ReportOutcome r = write_report(dir.string());
  ASSERT_GT(r.figures_drawn, 5) << "gnuplot is needed for the figures";
  std::string page = test::slurp(r.html);
  const auto end = page.rfind("</body>");
  ASSERT_NE(end, std::string::npos);
  page.replace(end, 7, kCheck);
  const fs::path checked = dir / "index_checked.html";
  std::ofstream(checked) << page;

  for (int width : {1920, 800}) {
    const json c = render(checked, width, dir);
    EXPECT_EQ(c.value("images", 0), r.figures_drawn) << width;
    EXPECT_EQ(c.value("broken", -1), 0) << width;
    EXPECT_LE(c.value("scrollWidth", 1 << 30), c.value("innerWidth", 0)) << width << " px: the page is wider";
    EXPECT_TRUE(c.value("wide", json::array()).empty()) << width << ": " << c.dump();
    ASSERT_GE(c.value("grids", 0), 1) << c.dump();
    EXPECT_EQ(c.value("columns", 0), width == 1920 ? 2 : 1) << width << " px: figures a row";
  }
  // Every figure's axes labelled in words: some word of four letters or more on each axis
  // (e.g. "position x", "time t", "L1 error of density"), never a bare symbol.
  const std::regex word("[A-Za-z]{4,}");
  int scripts = 0;
  for (auto& e : fs::directory_iterator(dir / "figures")) {
    if (e.path().extension() != ".gp") continue;
    ++scripts;
    const std::string gp = test::slurp(e.path());
    for (const char* axis : {"xlabel", "ylabel"}) {
      const std::regex label(std::string("set ") + axis + " '([^']*)'");
      std::smatch m;
      ASSERT_TRUE(std::regex_search(gp, m, label)) << e.path().filename() << " has no " << axis;
      for (auto it = std::sregex_iterator(gp.begin(), gp.end(), label); it != std::sregex_iterator(); ++it) {
        const std::string text = (*it)[1];
        EXPECT_TRUE(std::regex_search(text, word)) << e.path().filename() << ": " << axis << " '" << text << "'";
      }
    }
  }
  EXPECT_GT(scripts, 5);
  fs::remove_all(dir.parent_path());
}
