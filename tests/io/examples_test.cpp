// The example plots a user can copy (scripts/examples/plot_*.py, issue 24 item 7; matplotlib and
// h5py from Debian, run by /usr/bin/python3) redraw each figure family from a run directory: each
// script must run on a small run of its scene and write a PNG. The exact solutions come from
// `hydrobench reference` (HYDROBENCH points the scripts at this build's binary).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;
namespace fs = std::filesystem;

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool is_png(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  char b[8] = {};
  in.read(b, 8);
  return in.gcount() == 8 && b[1] == 'P' && b[2] == 'N' && b[3] == 'G' && fs::file_size(p) > 10000;
}

TEST(Examples, EveryPlotScriptRedrawsItsFigureFromARunDirectory) {
  if (sh("/usr/bin/python3 -c 'import matplotlib, h5py, scipy' > /dev/null 2>&1") != 0)
    FAIL() << "python3-matplotlib, python3-h5py or python3-scipy not installed (scripts/install-deps.sh installs them)";
  ScratchDir dir;
  const std::string hb = std::string(HB_BINARY_DIR) + "/hydrobench";
  struct Case {
    const char *script, *scene, *solver, *extra;
  };
  for (const Case& c :
       {Case{"plot_sod.py", "sod", "cartesian", "--n 64"}, Case{"plot_gresho.py", "gresho", "mfm", "--n 16"},
        Case{"plot_sedov.py", "sedov", "mfm", "--n 10"},
        Case{"plot_khi.py", "kelvin_helmholtz", "cartesian", "--n 32 --set t_end=1"},
        Case{"plot_blob.py", "blob_2d", "cartesian", "--n 16"}}) {
    const std::string run = dir.file(std::string(c.scene) + "_run"), png = dir.file(std::string(c.scene) + ".png");
    ASSERT_EQ(sh(hb + " run " + c.scene + " --solver " + c.solver + " " + c.extra + " --quiet --out " + run + " > " +
                 dir.file("run.log") + " 2>&1"),
              0)
        << c.scene;
    const std::string cmd = "HYDROBENCH=" + hb + " /usr/bin/python3 " + HB_SOURCE_DIR + "/scripts/examples/" +
                            c.script + " " + run + " --out " + png + " > " + dir.file("py.log") + " 2>&1";
    ASSERT_EQ(sh(cmd), 0) << cmd;
    EXPECT_TRUE(is_png(png)) << c.script;
  }
}

}  // namespace
}  // namespace hb
