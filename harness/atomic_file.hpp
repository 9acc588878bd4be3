// Atomic file output (DESIGN.md "Outputs are written to a temporary name and renamed, so a killed
// run never leaves a truncated file"). Everything hydrobench writes goes through here:
//   write_file_atomic(path, text)      text files (results JSON, CSV, gnuplot scripts...)
//   AtomicOutput out(path); write to out.temp_path(); out.commit();   files written by a library (HDF5)
// The temporary lives in the same directory as the target (so rename(2) is atomic: same file
// system), is named ".<name>.tmp.<pid>.<counter>.<random>", is created exclusively and never
// through a symbolic link (O_CREAT|O_EXCL|O_NOFOLLOW; HDF5 writers open it with H5F_ACC_EXCL,
// which is O_EXCL too), so a link planted under a guessed name cannot redirect the write to a file
// outside the run directory; it is fsync'ed before the rename, and removed if the writer throws
// before commit(). Errors throw IoError (exit 4) naming the path and errno text.
#pragma once
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <random>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace detail {

inline std::string atomic_temp_name(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path p(path);
  std::string name(1, '.');  // built by appending (GCC 12 warns falsely about "." + std::string)
  name.append(p.filename().string());
  name.append(".tmp.");
  name.append(std::to_string((long)::getpid()));
  name.push_back('.');
  name.append(std::to_string(counter.fetch_add(1)));
  // Unpredictable, so nobody can plant a file under the name first (O_EXCL would then refuse it).
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char hex[20];
  std::snprintf(hex, sizeof hex, ".%012llx", (unsigned long long)(rng() & 0xffffffffffffull));
  name.append(hex);
  return (p.parent_path() / name).string();
}

// Flushes a written file to disk (best effort on file systems that do not support it).
inline void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

[[noreturn]] inline void io_fail(const std::string& what, const std::string& path, int err) {
  throw IoError(what + " " + path + ": " + std::strerror(err));
}

}  // namespace detail

// A temporary name for `path`; commit() renames it into place, the destructor removes it otherwise.
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string path) : path_(std::move(path)), tmp_(detail::atomic_temp_name(path_)) {}
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  ~AtomicOutput() {
    if (!committed_) {
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  const std::string& temp_path() const { return tmp_; }
  const std::string& path() const { return path_; }
  // fsync + rename(temp, path). The temporary must be closed by its writer before this call.
  void commit() {
    detail::fsync_path(tmp_);
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) detail::io_fail("cannot rename temporary file to", path_, errno);
    committed_ = true;
    const auto dir = std::filesystem::path(path_).parent_path();
    detail::fsync_path(dir.empty() ? std::string(".") : dir.string());
  }

 private:
  std::string path_, tmp_;
  bool committed_ = false;
};

inline void write_file_atomic(const std::string& path, const std::string& content) {
  AtomicOutput out(path);
  const int fd = ::open(out.temp_path().c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) detail::io_fail("cannot create", out.temp_path(), errno);
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t w = ::write(fd, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      detail::io_fail("cannot write", out.path(), e);
    }
    p += w;
    left -= std::size_t(w);
  }
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int e = errno;
    ::close(fd);
    detail::io_fail("cannot sync", out.path(), e);
  }
  if (::close(fd) != 0) detail::io_fail("cannot close", out.path(), errno);
  out.commit();
}

}  // namespace hb
