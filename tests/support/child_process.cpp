#include "tests/support/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace hilt::testing {
namespace {

// The executable for argv[0]: itself when it names a path, else the first match on PATH; "" when
// there is none.
std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t at = 0; at <= dirs.size();) {
    const std::size_t colon = std::min(dirs.find(':', at), dirs.size());
    const std::string dir = dirs.substr(at, colon - at);
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    at = colon + 1;
  }
  return "";
}

// The parent's environment with `extra` (KEY=VALUE) added or replacing entries of the same key.
std::vector<std::string> environment_with(const std::vector<std::string>& extra) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const std::string& x : extra) replaced |= x.substr(0, x.find('=')) == key;
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), extra.begin(), extra.end());
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

std::vector<std::string> prepend(const std::string& first, std::vector<std::string> rest) {
  rest.insert(rest.begin(), first);
  return rest;
}

void make_pipe(int fds[2]) {
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
}

}  // namespace

ChildProcess::ChildProcess(std::vector<std::string> argv, ChildOptions options) {
  if (argv.empty()) throw std::runtime_error("ChildProcess: empty argv");
  const std::string program = find_program(argv[0]);
  if (program.empty()) {
    throw std::runtime_error("cannot run " + argv[0] + ": no such executable (nor on PATH)");
  }
  // Everything the child needs is prepared here: between fork and exec only async-signal-safe
  // calls are allowed (the test process has other threads).
  std::vector<std::string> env = environment_with(options.env);
  std::vector<char*> c_argv = c_strings(argv);
  std::vector<char*> c_env = c_strings(env);
  const std::string cwd = options.cwd.string();
  int out[2], err[2], exec_error[2];
  make_pipe(out);
  make_pipe(err);
  make_pipe(exec_error);  // closed by a successful exec; carries errno when exec fails
  make_pipe(wake_fd_);
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, STDIN_FILENO);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(options.merge_stderr ? out[1] : err[1], STDERR_FILENO);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);            // a test thread may block signals
    if (options.ignore_sigint) ::signal(SIGINT, SIG_IGN);  // inherited through exec
    int error = 0;
    if (cwd.empty() || ::chdir(cwd.c_str()) == 0) {
      ::execve(program.c_str(), c_argv.data(), c_env.data());
    }
    error = errno;
    [[maybe_unused]] const auto n = ::write(exec_error[1], &error, sizeof error);
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  ::close(exec_error[1]);
  int error = 0;
  const bool exec_failed = ::read(exec_error[0], &error, sizeof error) == sizeof error;
  ::close(exec_error[0]);
  out_fd_ = out[0];
  err_fd_ = err[0];
  if (exec_failed) {
    ::waitpid(pid_, nullptr, 0);
    exit_code_ = 127;
    for (int fd : {out_fd_, err_fd_, wake_fd_[0], wake_fd_[1]}) ::close(fd);
    throw std::runtime_error("cannot run " + program + ": " + std::strerror(error));
  }
  reader_ = std::thread([this] { read_until_end(); });
}

ChildProcess::ChildProcess(const std::string& program, std::vector<std::string> args,
                           ChildOptions options)
    : ChildProcess(prepend(program, std::move(args)), std::move(options)) {}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !exit_code_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  // A grandchild may still hold the pipes open: wake the reader instead of waiting for EOF.
  const char stop = 1;
  [[maybe_unused]] const auto n = ::write(wake_fd_[1], &stop, 1);
  if (reader_.joinable()) reader_.join();
  for (int fd : {out_fd_, err_fd_, wake_fd_[0], wake_fd_[1]}) ::close(fd);
}

void ChildProcess::signal(int sig) const {
  if (pid_ > 0 && !exit_code_) ::kill(pid_, sig);
}

void ChildProcess::read_until_end() {
  pollfd fds[3] = {{out_fd_, POLLIN, 0}, {err_fd_, POLLIN, 0}, {wake_fd_[0], POLLIN, 0}};
  std::string* buffers[2] = {&out_, &err_};
  while (fds[0].fd >= 0 || fds[1].fd >= 0) {
    if (::poll(fds, 3, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (fds[2].revents != 0) break;  // the destructor: stop reading
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char chunk[8192];
      const ssize_t n = ::read(fds[i].fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        fds[i].fd = -1;  // EOF: poll ignores negative descriptors
        continue;
      }
      std::lock_guard lock(mutex_);
      buffers[i]->append(chunk, static_cast<std::size_t>(n));
      changed_.notify_all();
    }
  }
  std::lock_guard lock(mutex_);
  ended_ = true;
  changed_.notify_all();
}

std::optional<int> ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!exit_code_) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(5ms);  // the poll interval of waitpid
  }
  // Its output to the end: there at once, unless a grandchild still holds the pipes open (then
  // what came within 1 s).
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, 1s, [this] { return ended_; });
  return exit_code_;
}

std::optional<std::string> ChildProcess::read_line(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] {
    return ended_ || out_.find('\n', line_cursor_) != std::string::npos;
  });
  const std::size_t newline = out_.find('\n', line_cursor_);
  if (newline == std::string::npos) return std::nullopt;
  std::string line = out_.substr(line_cursor_, newline - line_cursor_);
  line_cursor_ = newline + 1;
  return line;
}

std::string ChildProcess::read_all(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [this] { return ended_; });
  std::string rest = out_.substr(line_cursor_);
  line_cursor_ = out_.size();
  return rest;
}

std::string ChildProcess::out() const {
  std::lock_guard lock(mutex_);
  return out_;
}

std::string ChildProcess::err() const {
  std::lock_guard lock(mutex_);
  return err_;
}

ProgramResult run_program(std::vector<std::string> argv, std::chrono::milliseconds timeout,
                          ChildOptions options) {
  ChildProcess child(std::move(argv), std::move(options));
  const std::optional<int> code = child.wait(timeout);
  if (!code) {
    child.signal(SIGKILL);
    child.wait(5s);
  }
  return {code.value_or(-1), child.out(), child.err()};
}

bool program_on_path(const std::string& name) { return !find_program(name).empty(); }

}  // namespace hilt::testing
