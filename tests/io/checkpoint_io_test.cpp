// Checkpoints: exact round trip of reals (bit for bit), ints and strings; atomic writes; a missing,
// truncated, corrupted or foreign file is a ConfigError naming the file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "harness/checkpoint_io.hpp"
#include "harness/snapshot_io.hpp"
#include "io_test_util.hpp"

namespace hb {
namespace {

using hb::testing::ScratchDir;

Checkpoint sample_checkpoint() {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(-1, 1);
  Checkpoint c;
  std::vector<double> big(100000);
  for (auto& x : big) x = std::exp(30 * U(rng)) * U(rng);
  c.put("solver/state/rho", big);
  c.put("empty_reals", std::vector<double>{});
  c.put("specials",
        std::vector<double>{-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                            0.1 + 0.2, std::numeric_limits<double>::max(), std::nextafter(1.0, 2.0)});
  c.put_scalar("time", 0.30000000000000004);
  c.put_int("step", 123456789012345LL);
  c.put("ids", std::vector<std::int64_t>{std::numeric_limits<std::int64_t>::min(), -1, 0, 1,
                                         std::numeric_limits<std::int64_t>::max()});
  c.put("empty_ints", std::vector<std::int64_t>{});
  c.put_string("scene", R"({"name": "gresho", "gamma": 1.4, "source": "Kimmig — γ"})");
  c.put_string("", "empty key");
  c.put_string("odd%key/with.slashes", std::string("nul\0inside", 10));
  c.put_string("empty_string", "");
  c.put_string(".", "dot");
  c.put_scalar("%2F", 2.0);  // must not collide with the escaped name of "/"
  c.put_scalar("/", 1.0);
  return c;
}

template <class T>
bool bits_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(CheckpointIo, ExactRoundTrip) {
  ScratchDir dir;
  const Checkpoint c = sample_checkpoint();
  const std::string path = dir.file("run.chk");
  write_checkpoint(path, c);
  const Checkpoint r = read_checkpoint(path);
  EXPECT_EQ(r.file, path);
  ASSERT_EQ(r.all_reals().size(), c.all_reals().size());
  ASSERT_EQ(r.all_ints().size(), c.all_ints().size());
  ASSERT_EQ(r.all_strings().size(), c.all_strings().size());
  for (const auto& [k, v] : c.all_reals()) {
    ASSERT_TRUE(r.has(k)) << k;
    EXPECT_TRUE(bits_equal(v, r.reals(k))) << k;
  }
  for (const auto& [k, v] : c.all_ints()) EXPECT_EQ(v, r.ints(k)) << k;
  for (const auto& [k, v] : c.all_strings()) EXPECT_EQ(v, r.string(k)) << k;
  EXPECT_EQ(r.scalar("/"), 1.0);
  EXPECT_EQ(r.scalar("%2F"), 2.0);
  EXPECT_EQ(r.integer("step"), 123456789012345LL);
  EXPECT_EQ(r.string("odd%key/with.slashes").size(), 10u);
}

TEST(CheckpointIo, EmptyCheckpointRoundTrips) {
  ScratchDir dir;
  write_checkpoint(dir.file("empty.chk"), Checkpoint{});
  const Checkpoint r = read_checkpoint(dir.file("empty.chk"));
  EXPECT_TRUE(r.all_reals().empty() && r.all_ints().empty() && r.all_strings().empty());
}

TEST(CheckpointIo, AtomicWriteLeavesNoTemporary) {
  ScratchDir dir;
  const std::string path = dir.file("run.chk");
  write_checkpoint(path, sample_checkpoint());
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"run.chk"});
  Checkpoint small;
  small.put_int("step", 2);
  write_checkpoint(path, small);  // replaces the old one whole
  EXPECT_EQ(read_checkpoint(path).integer("step"), 2);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"run.chk"});
  EXPECT_THROW(write_checkpoint(dir.file("missing/dir/run.chk"), small), std::runtime_error);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"run.chk"});
}

void expect_config_error(const std::string& path, const char* what) {
  try {
    read_checkpoint(path);
    ADD_FAILURE() << what << ": expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), path) << what;
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": expected ConfigError, got " << e.what();
  }
}

TEST(CheckpointIo, MissingFileIsConfigError) {
  ScratchDir dir;
  expect_config_error(dir.file("nope.chk"), "missing file");
}

TEST(CheckpointIo, GarbageTruncatedAndForeignFilesAreConfigErrors) {
  ScratchDir dir;
  hb::testing::spit(dir.file("text.chk"), "not a checkpoint at all\n");
  expect_config_error(dir.file("text.chk"), "text file");
  hb::testing::spit(dir.file("zero.chk"), "");
  expect_config_error(dir.file("zero.chk"), "empty file");

  const std::string path = dir.file("trunc.chk");
  write_checkpoint(path, sample_checkpoint());
  const std::string bytes = hb::testing::slurp(path);
  for (double frac : {0.1, 0.5, 0.9, 0.999}) {
    hb::testing::spit(path, bytes.substr(0, std::size_t(bytes.size() * frac)));
    expect_config_error(path, "truncated file");
  }

  // A valid HDF5 file that is not a checkpoint (a snapshot).
  Snapshot s;
  s.resize(3);
  write_snapshot(dir.file("snap.hdf5"), s, SnapshotBox{}, {});
  expect_config_error(dir.file("snap.hdf5"), "snapshot instead of checkpoint");
}

TEST(CheckpointIo, CorruptedDataIsDetected) {
  ScratchDir dir;
  Checkpoint c;
  std::vector<double> v(4096);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1.0 + 1e-3 * double(i);
  c.put("rho", v);
  c.put_string("scene", std::string(2000, 'x') + "MARKER" + std::string(2000, 'y'));
  const std::string path = dir.file("c.chk");
  write_checkpoint(path, c);
  const std::string good = hb::testing::slurp(path);
  // One flipped bit inside the raw double data (found by its byte pattern): HDF5 itself cannot
  // notice, the checksum must.
  {
    std::string bad = good;
    const double probe = v[2001];
    const auto at = bad.find(std::string(reinterpret_cast<const char*>(&probe), sizeof probe));
    ASSERT_NE(at, std::string::npos);
    bad[at + 3] ^= 0x10;
    hb::testing::spit(path, bad);
    expect_config_error(path, "flipped bit in reals");
  }
  {
    std::string bad = good;
    const auto at = bad.find("MARKER");
    ASSERT_NE(at, std::string::npos);
    bad[at] = 'N';
    hb::testing::spit(path, bad);
    expect_config_error(path, "changed byte in a string");
  }
  // Garbage over the superblock / object headers at the start.
  {
    std::string bad = good;
    for (std::size_t i = 0; i < 64; ++i) bad[i] = char(0xA5);
    hb::testing::spit(path, bad);
    expect_config_error(path, "overwritten header");
  }
  hb::testing::spit(path, good);
  EXPECT_NO_THROW(read_checkpoint(path));
}

TEST(CheckpointIo, MissingEntryNamesTheFile) {
  ScratchDir dir;
  write_checkpoint(dir.file("c.chk"), sample_checkpoint());
  const Checkpoint r = read_checkpoint(dir.file("c.chk"));
  try {
    r.reals("not_there");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), dir.file("c.chk"));
    EXPECT_EQ(e.key(), "not_there");
  }
}

}  // namespace
}  // namespace hb
