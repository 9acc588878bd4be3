// write_file_atomic: content lands whole, no temporary remains, failures leave the old file intact.
#include <gtest/gtest.h>

#include "harness/atomic_file.hpp"
#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  ScratchDir dir;
  const std::string path = dir.file("results.json");
  std::string big(3 << 20, 'a');
  big += "end";
  write_file_atomic(path, big);
  EXPECT_EQ(hb::testing::slurp(path), big);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"results.json"});
  write_file_atomic(path, "{}\n");
  EXPECT_EQ(hb::testing::slurp(path), "{}\n");
  write_file_atomic(path, "");
  EXPECT_EQ(hb::testing::slurp(path), "");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"results.json"});
}

TEST(AtomicFile, TemporaryIsInTheSameDirectoryAndRemovedOnFailure) {
  ScratchDir dir;
  const std::string path = dir.file("out.csv");
  {
    AtomicOutput out(path);
    EXPECT_EQ(std::filesystem::path(out.temp_path()).parent_path(), dir.path());
    EXPECT_NE(out.temp_path(), path);
    hb::testing::spit(out.temp_path(), "partial");
    // no commit(): as if the writer threw half-way
  }
  EXPECT_TRUE(dir.entries().empty());
  write_file_atomic(path, "old\n");
  EXPECT_THROW(write_file_atomic(dir.file("missing/out.csv"), "x"), std::runtime_error);
  EXPECT_EQ(hb::testing::slurp(path), "old\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.csv"});
}

TEST(AtomicFile, DistinctTemporariesForConcurrentWriters) {
  ScratchDir dir;
  AtomicOutput a(dir.file("x")), b(dir.file("x"));
  EXPECT_NE(a.temp_path(), b.temp_path());
}

}  // namespace
}  // namespace hb
