// libFuzzer target: Modbus replies as hilt's clients see them, over a real loopback TCP
// connection and libmodbus: the RINS-MB-1 unit link (identity, the record windows it polls,
// commands) and the TT-MB-1 turntable client (identity, status, enable, a move). A server thread
// here answers each request with the next reply PDU of the input, under a correct MBAP header
// (the request's transaction id, its unit), so that the fuzzer works on what the clients decode:
// function codes, byte counts, register blocks, exception codes, windows and their counters.
// Input: byte 0 chooses the client (even: unit, odd: turntable); then replies, each one length
// byte and that many PDU bytes. When the input ends the server closes the connection. Every
// outcome must be a reading or a hilt::Error naming what failed: no crash, hang, or other
// exception.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "rins_io/link_spec.hpp"
#include "turntable/modbus_turntable.hpp"

namespace {

void fail(const char* what) {
  std::fprintf(stderr, "%s\n", what);
  std::abort();
}

bool read_exact(int fd, std::uint8_t* out, std::size_t n) {
  std::size_t at = 0;
  while (at < n) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 500) <= 0) return false;
    const ssize_t got = ::recv(fd, out + at, n - at, 0);
    if (got <= 0) return false;
    at += static_cast<std::size_t>(got);
  }
  return true;
}

// Answers the requests of one input's client with that input's replies, one connection at a time.
class ReplyServer {
 public:
  ReplyServer() {
    listen_ = ::socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(listen_, 8) != 0)
      fail("cannot listen on loopback");
    socklen_t len = sizeof addr;
    ::getsockname(listen_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    std::thread([this] { serve(); }).detach();
  }
  int port() const { return port_; }

  // The replies for the next client's requests (shared by its reconnections).
  void load(std::span<const std::uint8_t> replies) {
    std::lock_guard lock(mutex_);
    replies_.assign(replies.begin(), replies.end());
    at_ = 0;
  }

 private:
  void serve() {
    while (true) {
      const int fd = ::accept(listen_, nullptr, nullptr);
      if (fd < 0) continue;
      answer(fd);
      ::close(fd);
    }
  }

  void answer(int fd) {
    std::uint8_t header[7];
    while (read_exact(fd, header, 7)) {
      const std::size_t length = (header[4] << 8) | header[5];
      std::vector<std::uint8_t> request(length > 0 ? length - 1 : 0);
      if (!request.empty() && !read_exact(fd, request.data(), request.size())) return;
      std::vector<std::uint8_t> reply;
      {
        std::lock_guard lock(mutex_);
        if (at_ >= replies_.size()) return;  // the input is used up: close
        const std::size_t n = std::min<std::size_t>(replies_[at_], replies_.size() - at_ - 1);
        reply.assign(header, header + 7);
        reply[2] = reply[3] = 0;
        reply[4] = static_cast<std::uint8_t>((n + 1) >> 8);
        reply[5] = static_cast<std::uint8_t>((n + 1) & 0xFF);
        reply.insert(reply.end(), replies_.begin() + static_cast<std::ptrdiff_t>(at_ + 1),
                     replies_.begin() + static_cast<std::ptrdiff_t>(at_ + 1 + n));
        at_ += 1 + n;
      }
      if (::send(fd, reply.data(), reply.size(), MSG_NOSIGNAL) < 0) return;
    }
  }

  int listen_ = -1;
  int port_ = 0;
  std::mutex mutex_;
  std::vector<std::uint8_t> replies_;
  std::size_t at_ = 0;
};

void drive_unit(int port) {
  const std::string spec = "modbus-tcp:127.0.0.1:" + std::to_string(port) + "?unit=1&timeout=0.005";
  const std::unique_ptr<hilt::rins_io::Link> link =
      hilt::rins_io::open_link(hilt::rins_io::parse_link_spec(spec));
  std::vector<std::uint8_t> buffer(4096);
  for (int i = 0; i < 8; ++i) link->read_some(buffer, std::chrono::milliseconds(2));
  const std::uint8_t start_scheme[] = {0xA5, 0x5A, 0x10, 0x00, 0x00, 0x00};  // any bytes
  link->write(start_scheme);
  link->read_some(buffer, std::chrono::milliseconds(2));
}

void drive_turntable(int port) {
  hilt::turntable::ModbusOptions o;
  o.endpoint.host = "127.0.0.1";
  o.endpoint.port = port;
  o.response_timeout_s = 0.005;
  o.retries = 1;
  hilt::turntable::ModbusTurntable table(o);
  table.connect();
  table.identify();
  table.status();
  table.enable();
  table.move_to(hilt::turntable::Axis::kInner, 10, 5, 5);
  table.status();
  table.stop_all();
  table.disable();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ReplyServer* server = new ReplyServer();  // lives until the process ends
  if (size == 0) return 0;
  server->load(std::span<const std::uint8_t>(data + 1, size - 1));
  try {
    if (data[0] % 2 == 0)
      drive_unit(server->port());
    else
      drive_turntable(server->port());
  } catch (const hilt::Error&) {
    // A refusal naming what failed: the expected outcome of most inputs.
  }
  return 0;
}
