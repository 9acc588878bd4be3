// A run directory belongs to one run (DESIGN.md conventions). RunDirLock takes it:
//  - the lock is a file `.hydrobench.lock` created with O_CREAT|O_EXCL (atomic on local file
//    systems and on NFSv3+ / Lustre, unlike flock), holding host, pid and the process start time;
//    a lock whose process is gone (same host, no such pid or another start time) is stale and is
//    taken over; a live one is an IoError (exit 4) naming its host and pid; on a shared file system
//    a lock of another host is live while its holder's heartbeat (mtime touched every 30 s by a
//    thread) is younger than 2 minutes;
//  - under the lock, temp files of dead writers (".NAME.tmp.*", see atomic_file.hpp) are removed;
//  - a directory that holds another run's files (results.json, checkpoint.h5, snapshot_*.h5) is
//    refused unless the caller replaces them (--replace) or continues that run (--restart of its
//    own checkpoint).
#pragma once
#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace hb {

class RunDirLock {
 public:
  RunDirLock();  // holds nothing
  // Creates `dir` if needed and takes its lock. Throws IoError (exit 4) if it cannot be created or
  // written, or if another live run holds it.
  explicit RunDirLock(const std::string& dir);
  RunDirLock(RunDirLock&& o) noexcept;
  RunDirLock& operator=(RunDirLock&& o) noexcept;
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;
  ~RunDirLock();
  void release();
  bool held() const { return !lock_path_.empty(); }

  static constexpr std::chrono::seconds kHeartbeat{30}, kStaleAfter{120};

 private:
  struct Heartbeat;
  void start_heartbeat();
  void stop_heartbeat();
  std::string lock_path_;
  std::unique_ptr<Heartbeat> heartbeat_;
};

// The files of a run in `dir`: results.json, checkpoint.h5, snapshot_NNN.h5 (names, not paths).
std::vector<std::string> run_files_in(const std::string& dir);

// Removes the temporary files atomic writers left behind (the caller holds the directory's lock,
// so no live writer owns them). Returns how many were removed.
int remove_stale_temporaries(const std::string& dir);

}  // namespace hb
