#include "harness/run_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <condition_variable>
#include <ctime>
#include <mutex>
#include <thread>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

#include "problems/vocabulary/errors.hpp"

namespace hb {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = ".hydrobench.lock";

std::string host_name() {
  char h[256] = {0};
  ::gethostname(h, sizeof h - 1);
  return h;
}

// Field 22 of /proc/PID/stat (start time in clock ticks since boot): with the pid it names one
// process, so a pid reused after a crash does not keep a stale lock alive. "" if unknown.
std::string start_time_of(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  if (!std::getline(in, s)) return "";
  const auto close = s.rfind(')');  // the command name may hold spaces and parentheses
  if (close == std::string::npos) return "";
  std::istringstream f(s.substr(close + 2));
  std::string field;
  for (int k = 3; k <= 22 && (f >> field); ++k)
    if (k == 22) return field;
  return "";
}

// A process that has exited but was not reaped (its parent died too, and nobody reaps orphans in a
// container without an init) still answers kill(pid, 0): state Z in /proc/PID/stat.
bool is_zombie(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  if (!std::getline(in, s)) return false;
  const auto close = s.rfind(')');
  return close != std::string::npos && close + 2 < s.size() && (s[close + 2] == 'Z' || s[close + 2] == 'X');
}

struct LockOwner {
  std::string host, start;
  long pid = -1;
};

LockOwner read_owner(const std::string& path) {
  LockOwner o;
  std::ifstream in(path);
  in >> o.host >> o.pid >> o.start;
  return o;
}

// A lock of another machine cannot be checked by pid, so its holder keeps its mtime fresh (the
// heartbeat, every kHeartbeat); one not touched for kStaleAfter is from a job that died on its
// node (a killed batch job on a shared file system), and a resumed sweep on another node takes it.
bool heartbeat_fresh(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  return std::difftime(std::time(nullptr), st.st_mtime) < double(RunDirLock::kStaleAfter.count());
}

bool owner_alive(const LockOwner& o, const std::string& path) {
  if (o.host != host_name()) return heartbeat_fresh(path);
  if (o.pid <= 0) return false;
  if (::kill((pid_t)o.pid, 0) != 0 && errno == ESRCH) return false;
  if (is_zombie(o.pid)) return false;
  const std::string now = start_time_of(o.pid);
  return now.empty() || o.start.empty() || now == o.start;
}

}  // namespace

RunDirLock::RunDirLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create the run directory " + dir + ": " + ec.message());
  const std::string path = (fs::path(dir) / kLockName).string();
  const long pid = (long)::getpid();
  const std::string content = host_name() + " " + std::to_string(pid) + " " + start_time_of(pid) + "\n";
  for (int attempt = 0; attempt < 2; ++attempt) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) {
      const bool ok = ::write(fd, content.data(), content.size()) == (ssize_t)content.size();
      const int e = errno;
      ::close(fd);
      if (!ok) {
        ::unlink(path.c_str());
        throw IoError("cannot write the lock file " + path + ": " + std::strerror(e));
      }
      lock_path_ = path;
      start_heartbeat();
      return;
    }
    if (errno != EEXIST) {
      const int e = errno;
      throw IoError("cannot write to the run directory " + dir + " (lock file " + path + "): " + std::strerror(e));
    }
    const LockOwner o = read_owner(path);
    if (owner_alive(o, path))
      throw IoError("the run directory " + dir + " is in use by process " + std::to_string(o.pid) + " on " +
                    (o.host.empty() ? std::string("an unknown host") : o.host) + " (lock file " + path +
                    "); wait for it, or remove the lock file if that run is gone");
    // Stale: its process is gone. Whoever unlinks first retakes it; a racing second one retries.
    ::unlink(path.c_str());
  }
  throw IoError("cannot take the lock " + path + " (another run took it first)");
}

struct RunDirLock::Heartbeat {
  std::mutex m;
  std::condition_variable cv;
  bool stop = false;
  std::thread t;
};

RunDirLock::RunDirLock() = default;

void RunDirLock::start_heartbeat() {
  heartbeat_ = std::make_unique<Heartbeat>();
  Heartbeat* h = heartbeat_.get();
  const std::string path = lock_path_;
  h->t = std::thread([h, path] {
    std::unique_lock<std::mutex> l(h->m);
    while (!h->cv.wait_for(l, kHeartbeat, [h] { return h->stop; })) ::utimensat(AT_FDCWD, path.c_str(), nullptr, 0);
  });
}

void RunDirLock::stop_heartbeat() {
  if (!heartbeat_) return;
  {
    std::lock_guard<std::mutex> l(heartbeat_->m);
    heartbeat_->stop = true;
  }
  heartbeat_->cv.notify_all();
  heartbeat_->t.join();
  heartbeat_.reset();
}

RunDirLock::RunDirLock(RunDirLock&& o) noexcept
    : lock_path_(std::move(o.lock_path_)), heartbeat_(std::move(o.heartbeat_)) {
  o.lock_path_.clear();
}

RunDirLock& RunDirLock::operator=(RunDirLock&& o) noexcept {
  if (this != &o) {
    release();
    lock_path_ = std::move(o.lock_path_);
    heartbeat_ = std::move(o.heartbeat_);
    o.lock_path_.clear();
  }
  return *this;
}

RunDirLock::~RunDirLock() { release(); }

void RunDirLock::release() {
  stop_heartbeat();
  if (lock_path_.empty()) return;
  ::unlink(lock_path_.c_str());
  lock_path_.clear();
}

std::vector<std::string> run_files_in(const std::string& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n == "results.json" || n == "checkpoint.h5" || n == "snapshots.xdmf" || (n.rfind("snapshot_", 0) == 0 && (n.ends_with(".h5") || n.ends_with(".xdmf") || n.ends_with(".athdf"))))
      v.push_back(n);
  }
  std::sort(v.begin(), v.end());
  return v;
}

int remove_stale_temporaries(const std::string& dir) {
  int removed = 0;
  std::error_code ec;
  std::vector<fs::path> victims;
  for (auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 1 && n[0] == '.' && n.find(".tmp.") != std::string::npos && n != kLockName)
      victims.push_back(e.path());
  }
  for (auto& p : victims) {
    // remove() unlinks a symlink itself, never what it points to
    if (fs::remove(p, ec)) ++removed;
  }
  return removed;
}

}  // namespace hb
