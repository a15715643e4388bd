#pragma once
// Test helper: a real pseudo-terminal pair (openpty). The test keeps the master; the code under
// test opens the slave by its path, as it would open /dev/ttyUSB0.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilt::rins_io::testing {

class PtyPair {
 public:
  PtyPair() {
    char name[256] = {};
    int slave = -1;
    if (::openpty(&master_, &slave, name, nullptr, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
    ::close(slave);
    slave_path_ = name;
  }
  ~PtyPair() { close_master(); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  const std::string& slave_path() const { return slave_path_; }
  int master() const { return master_; }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  void write(std::span<const std::uint8_t> bytes) const {
    std::size_t at = 0;
    while (at < bytes.size()) {
      const auto n = ::write(master_, bytes.data() + at, bytes.size() - at);
      if (n < 0) throw std::runtime_error("write to pty master failed");
      at += static_cast<std::size_t>(n);
    }
  }
  // Reads what the slave side sent, waiting up to `timeout` for `want` bytes.
  std::vector<std::uint8_t> read(std::size_t want, std::chrono::milliseconds timeout) const {
    std::vector<std::uint8_t> out;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (out.size() < want && std::chrono::steady_clock::now() < deadline) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 20) <= 0) continue;
      std::uint8_t buf[4096];
      const auto n = ::read(master_, buf, sizeof buf);
      if (n <= 0) break;
      out.insert(out.end(), buf, buf + n);
    }
    return out;
  }

 private:
  int master_ = -1;
  std::string slave_path_;
};

}  // namespace hilt::rins_io::testing
