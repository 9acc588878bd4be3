// `hydrobench reference` command line (harness/reference_cli.hpp):
// output formats of the foundation issue item 5, and exit status 2 with a message naming the flag.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "harness/reference_cli.hpp"

namespace {

struct Run {
  int rc;
  std::string out, err;
};

Run run(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int rc = hb::reference_cli(args, out, err);
  return {rc, out.str(), err.str()};
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::vector<double> fields(const std::string& line) {
  std::vector<double> v;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) v.push_back(std::strtod(f.c_str(), nullptr));
  return v;
}

}  // namespace

TEST(ReferenceCli, RiemannStar) {
  const auto r = run({"riemann", "--gamma", "1.4", "--left", "1,0,1", "--right", "0.125,0,0.1", "--star"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0], "p_star,u_star,rho_star_left,rho_star_right");
  EXPECT_EQ(l[1], "0.3031301781,0.92745262,0.4263194282,0.2655737117");  // Toro 0.30313 0.92745 ...
}

TEST(ReferenceCli, RiemannProfileBothFlagForms) {
  for (const auto& args :
       {std::vector<std::string>{"riemann", "--gamma=1.4", "--left=1,0,1", "--right=0.125,0,0.1", "--x0=0.5", "--t=0.2",
                                 "--x=-0.5:1.5:21"},
        std::vector<std::string>{"riemann", "--gamma", "1.4", "--left", "1,0,1", "--right", "0.125,0,0.1", "--x0",
                                 "0.5", "--t", "0.2", "--x", "-0.5:1.5:21"}}) {
    const auto r = run(args);
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto l = lines(r.out);
    ASSERT_EQ(l.size(), 22u);
    EXPECT_EQ(l[0], "x,rho,v,P");
    EXPECT_EQ(l[1], "-0.5,1,0,1");
    EXPECT_EQ(l[21], "1.5,0.125,0,0.1");
    EXPECT_EQ(l[11], "0.5,0.4263194282,0.92745262,0.3031301781");  // xi = 0: left star state
    const auto fan = fields(l[9]);  // x = 0.3, xi = -1: in the fan (-1.183 < xi < -0.070), where
    ASSERT_EQ(fan.size(), 4u);      // u = 2/(g+1) (c_L + xi) (Toro eq. 4.56)
    EXPECT_NEAR(fan[0], 0.3, 1e-15);
    EXPECT_NEAR(fan[2], (std::sqrt(1.4) - 1) / 1.2, 1e-9);
  }
}

TEST(ReferenceCli, RiemannAtTimeZeroIsInitialData) {
  const auto r =
      run({"riemann", "--gamma", "1.4", "--left", "1,0,1", "--right", "0.125,0,0.1", "--t", "0", "--x", "-1:1:3"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "x,rho,v,P\n-1,1,0,1\n0,0.125,0,0.1\n1,0.125,0,0.1\n");
}

TEST(ReferenceCli, Sedov) {
  const auto r = run({"sedov", "--dim", "3", "--gamma", "1.6666666666666667", "--energy", "1", "--rho", "1", "--t",
                      "0.05", "--r", "0:0.5:51"});
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 53u);
  ASSERT_EQ(l[0].rfind("# r_shock=", 0), 0u);
  EXPECT_NEAR(std::strtod(l[0].c_str() + 10, nullptr), 0.347, 0.0005);
  EXPECT_EQ(l[1], "r,rho,v,P");
  EXPECT_EQ(l.back(), "0.5,1,0,0");
  const auto near_shock = fields(l[2 + 34]);  // r = 0.34, just inside the shock: dense shell
  EXPECT_GT(near_shock[1], 2.5);
}

TEST(ReferenceCli, NohAndGresho) {
  auto r = run({"noh", "--dim", "3", "--gamma", "1.6666666666666667", "--t", "0.6", "--r", "0.1:0.3:2"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "r,rho,v,P\n0.1,64,0,21.33333333\n0.3,9,-1,0\n");
  r = run({"gresho", "--r=0:0.4:3"});
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out, "r,vphi,P\n0,0,5\n0.2,1,5.5\n0.4,0,5.772588722\n");
}

TEST(ReferenceCli, HelpAndNoArguments) {
  auto r = run({"--help"});
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("riemann --gamma G"), std::string::npos);
  r = run({});
  EXPECT_EQ(r.rc, 2);
  EXPECT_TRUE(r.out.empty());
}

// Bad arguments: exit 2, nothing on stdout, the message names the flag and what was expected.
TEST(ReferenceCli, BadArguments) {
  struct Case {
    std::vector<std::string> args;
    std::vector<std::string> must_say;
  };
  const std::vector<std::string> ok = {"--left", "1,0,1", "--right", "0.125,0,0.1"};
  auto riemann = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = {"riemann"};
    a.insert(a.end(), ok.begin(), ok.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Case cases[] = {
      {riemann({"--gamma", "1", "--star"}), {"--gamma", "> 1", "'1'"}},
      {riemann({"--gamma", "abc", "--star"}), {"--gamma", "a number"}},
      {riemann({"--star"}), {"--gamma", "missing"}},
      {riemann({"--gamma", "1.4", "--x", "0:1:5"}), {"--t", "missing"}},
      {riemann({"--gamma", "1.4", "--t", "0.2", "--x", "0:1"}), {"--x", "A:B:N"}},
      {riemann({"--gamma", "1.4", "--t", "0.2", "--x", "0:1:0"}), {"--x", "N >= 1"}},
      {riemann({"--gamma", "1.4", "--t", "-1", "--x", "0:1:3"}), {"--t", ">= 0"}},
      {riemann({"--gamma", "1.4", "--foo", "3"}), {"--foo", "unknown flag"}},
      {riemann({"--gamma", "1.4", "--star", "--t", "0.2"}), {"--t", "not used with --star"}},
      {riemann({"--gamma", "1.4", "--gamma", "1.4", "--star"}), {"--gamma", "more than once"}},
      {riemann({"--gamma"}), {"--gamma", "expected a value"}},
      {{"riemann", "--gamma", "1.4", "--left", "1,0", "--right", "1,0,1", "--star"}, {"--left", "RHO,V,P"}},
      {{"riemann", "--gamma", "1.4", "--left", "1,0,1", "--right", "1,0,-1", "--star"}, {"--right", "P >= 0"}},
      {{"sedov", "--dim", "4", "--gamma", "1.4", "--energy", "1", "--rho", "1", "--t", "1", "--r", "0:1:2"},
       {"--dim", "1, 2 or 3"}},
      {{"sedov", "--dim", "3", "--gamma", "1.4", "--energy", "1", "--rho", "1", "--t", "0", "--r", "0:1:2"},
       {"--t", "> 0"}},
      {{"noh", "--dim", "2", "--gamma", "1.4", "--t", "1"}, {"--r", "missing"}},
      {{"gresho", "0:1:3"}, {"0:1:3", "unexpected argument"}},
      {{"blast"}, {"unknown solution", "blast"}},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    std::string joined;
    for (const auto& a : c.args) joined += a + " ";
    EXPECT_EQ(r.rc, 2) << joined;
    EXPECT_TRUE(r.out.empty()) << joined << "\n" << r.out;
    for (const auto& s : c.must_say) EXPECT_NE(r.err.find(s), std::string::npos) << joined << "\n" << r.err;
  }
}
