#pragma once
// A child process for the tests that drive real executables (hilt, socat, sqlite3, python3):
// stdin from /dev/null, stdout and stderr captured by a reader thread (so a chatty child never
// blocks on a full pipe), waits with a deadline, signals, and a destructor that kills (SIGKILL)
// and reaps a child still running, so a failing test never leaves a `hilt sim` behind.
//
//   ChildProcess sim({HILT_EXE, "sim", "--rins-tcp", "0"});
//   const std::optional<std::string> where = sim.read_line(10s);  // its first stdout line
//   sim.signal(SIGTERM);
//   EXPECT_EQ(sim.wait(5s), 0) << sim.err();
#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace hilt::testing {

using namespace std::chrono_literals;

struct ChildOptions {
  bool merge_stderr = false;          // stderr into the stdout stream (one interleaved text)
  bool ignore_sigint = false;         // start with SIGINT ignored, as a shell's background job does
  std::vector<std::string> env = {};  // KEY=VALUE entries added to (or replacing) the environment
  std::filesystem::path cwd = {};     // working directory (empty: the test's)
};

class ChildProcess {
 public:
  // argv[0] is a path or a name looked up on PATH. Throws std::runtime_error when it cannot start.
  explicit ChildProcess(std::vector<std::string> argv, ChildOptions options = {});
  // `program` with `args`: ChildProcess(HILT_EXE, {"sim", "--rins-tcp", "0"}).
  ChildProcess(const std::string& program, std::vector<std::string> args,
               ChildOptions options = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int sig) const;

  // The exit code (128 + signal when a signal ended it) once the child has exited and its output
  // has been read (to the end, or for 1 s if a grandchild still holds the pipes); nullopt if it is
  // still running after `timeout` (it is left running).
  std::optional<int> wait(std::chrono::milliseconds timeout = 60s);

  // The next stdout line not yet returned, without its newline; nullopt on timeout or at the end.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  // Everything on stdout after the last line read_line returned, until the end or the timeout.
  std::string read_all(std::chrono::milliseconds timeout);

  std::string out() const;  // all of stdout so far
  std::string err() const;  // all of stderr so far (empty with merge_stderr)

 private:
  void read_until_end();

  pid_t pid_ = -1;
  std::optional<int> exit_code_;
  int out_fd_ = -1, err_fd_ = -1, wake_fd_[2] = {-1, -1};
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::string out_, err_;
  std::size_t line_cursor_ = 0;
  bool ended_ = false;  // both pipes at EOF
  std::thread reader_;
};

struct ProgramResult {
  int exit_code = -1;  // -1: still running at the timeout (then killed)
  std::string out, err;
};

// Runs a program to its end.
ProgramResult run_program(std::vector<std::string> argv, std::chrono::milliseconds timeout = 120s,
                          ChildOptions options = {});

// True when `name` is an executable on PATH (socat, sqlite3, chromium).
bool program_on_path(const std::string& name);

}  // namespace hilt::testing
