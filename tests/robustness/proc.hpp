// Runs the hydrobench binary as a child process, the way a user or a batch script does, and tells
// an exit status from a death by a signal (a crash must never pass for an error message).
// HYDROBENCH_EXE overrides the binary (to show that a test fails on an older build).
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace hb::test {

inline std::string hydrobench_exe() {
  const char* e = std::getenv("HYDROBENCH_EXE");
  return e && *e ? std::string(e) : std::string(HB_BINARY_DIR) + "/hydrobench";
}

struct ProcOptions {
  std::string cwd;        // "" = the test's own
  long fsize_limit = -1;  // RLIMIT_FSIZE in bytes, SIGXFSZ ignored (writes then fail with EFBIG)
  std::vector<std::pair<std::string, std::string>> env;  // added to the environment
};

inline ProcOptions in_dir(const std::string& cwd, std::vector<std::pair<std::string, std::string>> env = {}) {
  ProcOptions o;
  o.cwd = cwd;
  o.env = std::move(env);
  return o;
}
inline ProcOptions file_size_limit(long bytes) {
  ProcOptions o;
  o.fsize_limit = bytes;
  return o;
}
inline ProcOptions with_env(std::vector<std::pair<std::string, std::string>> env) {
  ProcOptions o;
  o.env = std::move(env);
  return o;
}

struct ProcResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  std::string output;  // stdout and stderr
  bool crashed() const { return signal != 0; }
  std::string describe() const {
    return (signal ? "signal " + std::to_string(signal) : "exit " + std::to_string(exit_code)) + ": " +
           output.substr(0, 2000);
  }
};

class Child {
 public:
  Child(const std::vector<std::string>& args, const ProcOptions& o = {}) {
    static int counter = 0;
    log_ = (std::filesystem::temp_directory_path() /
            ("hb_proc_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log"))
               .string();
    std::vector<std::string> argv = {hydrobench_exe()};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      const int null = ::open("/dev/null", O_RDONLY);
      ::dup2(null, 0);
      if (!o.cwd.empty() && ::chdir(o.cwd.c_str()) != 0) ::_exit(126);
      for (auto& [k, v] : o.env) ::setenv(k.c_str(), v.c_str(), 1);
      if (o.fsize_limit >= 0) {
        ::signal(SIGXFSZ, SIG_IGN);
        rlimit rl{(rlim_t)o.fsize_limit, (rlim_t)o.fsize_limit};
        ::setrlimit(RLIMIT_FSIZE, &rl);
      }
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
      cargv.push_back(nullptr);
      ::execv(cargv[0], cargv.data());
      ::_exit(127);
    }
  }
  pid_t pid() const { return pid_; }
  void kill(int sig) const { ::kill(pid_, sig); }
  ProcResult wait() {
    ProcResult r;
    int st = 0;
    while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    if (WIFEXITED(st)) r.exit_code = WEXITSTATUS(st);
    if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
    std::ifstream in(log_);
    std::ostringstream s;
    s << in.rdbuf();
    r.output = s.str();
    std::filesystem::remove(log_);
    return r;
  }
  // The child's output so far.
  std::string output_so_far() const {
    std::ifstream in(log_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

inline ProcResult hydrobench(const std::vector<std::string>& args, const ProcOptions& o = {}) {
  return Child(args, o).wait();
}

inline std::filesystem::path scratch(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("hb_hard_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

// Temporary files an atomic writer left (".NAME.tmp.*") anywhere below `dir`.
inline std::vector<std::string> leftover_temporaries(const std::filesystem::path& dir) {
  std::vector<std::string> v;
  std::error_code ec;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp.") != std::string::npos) v.push_back(e.path().string());
  }
  return v;
}

}  // namespace hb::test
