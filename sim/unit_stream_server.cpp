#include "sim/unit_stream_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "sim/raw_pty.hpp"

namespace hilt::sim {
namespace {

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) noexcept : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      reset();
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  ~Fd() { reset(); }
  void reset() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int get() const noexcept { return fd_; }
  explicit operator bool() const noexcept { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

[[noreturn]] void sys_error(const std::string& what) {
  throw Error(what + ": " + std::strerror(errno));
}

void set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) sys_error("fcntl O_NONBLOCK");
}

bool would_block(int err) noexcept { return err == EAGAIN || err == EWOULDBLOCK || err == EINTR; }

}  // namespace

struct UnitStreamServer::Impl {
  Fd listen, data, pty_slave;
  std::string description, symlink;
  std::vector<std::uint8_t> queued;
  std::size_t sent = 0;  // bytes at the front of `queued` already written
  std::size_t max_queued = kMaxQueuedBytes;
  std::uint64_t dropped = 0;
  bool tcp = false, up = true;
  int port = 0;  // the TCP port, kept for the line coming back

  ~Impl() {
    if (symlink.empty()) return;
    std::error_code ec;
    std::filesystem::remove(symlink, ec);
  }

  std::size_t pending() const noexcept { return queued.size() - sent; }

  void open_pty(const std::string& link_path) {
    const RawPty pty = open_raw_pty("the unit's pty");
    data = Fd(pty.master);
    pty_slave = Fd(pty.slave);
    set_nonblocking(pty.master);
    description = pty.name;
    if (link_path.empty()) return;
    point_symlink(link_path, pty.name);
    symlink = link_path;
  }

  void open_tcp(int wanted_port) {
    listen = Fd(::socket(AF_INET, SOCK_STREAM, 0));
    if (!listen) sys_error("socket");
    const int one = 1;
    ::setsockopt(listen.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(wanted_port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(listen.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0)
      sys_error("--rins-tcp: cannot bind 127.0.0.1:" + std::to_string(wanted_port));
    if (::listen(listen.get(), 1) < 0) sys_error("listen");
    socklen_t len = sizeof addr;
    ::getsockname(listen.get(), reinterpret_cast<sockaddr*>(&addr), &len);
    set_nonblocking(listen.get());
    port = ntohs(addr.sin_port);
    description = "tcp:127.0.0.1:" + std::to_string(port);
  }

  // The connection reset (RST, as a device server that reboots), not closed in order.
  void reset_connection() {
    if (!data) return;
    const linger hard{1, 0};
    ::setsockopt(data.get(), SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
    data.reset();
  }

  // True while the TCP host is still there (a host that closed is noticed before a new one is
  // turned away: a host reconnecting after a loss it saw first is not refused).
  bool host_alive() const {
    std::uint8_t byte;
    const ssize_t n = ::recv(data.get(), &byte, 1, MSG_PEEK | MSG_DONTWAIT);
    return n > 0 || (n < 0 && would_block(errno));
  }

  // One host at a time, as a device server with one connection in TCP-server mode: a second is
  // accepted and closed at once, and the first keeps its stream.
  void accept_host() {
    if (!listen) return;
    const int client = ::accept(listen.get(), nullptr, nullptr);
    if (client < 0) return;
    if (data && !host_alive()) {
      spdlog::info("sim: host disconnected");
      data.reset();
    }
    if (data) {
      spdlog::warn("sim: a second host on {} refused: the unit's line is in use", description);
      ::close(client);
      return;
    }
    data = Fd(client);
    set_nonblocking(client);
    spdlog::info("sim: host connected on {}", description);
  }

  // Returns false when the TCP host has gone (the connection is closed then).
  bool read_host(rins_io::ByteSink& from_host) {
    std::uint8_t buffer[4096];
    for (;;) {
      const ssize_t n = ::read(data.get(), buffer, sizeof buffer);
      if (n > 0) {
        from_host.on_bytes(std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(n)));
        continue;
      }
      // Only a TCP host goes away: the pty keeps its slave open, so its master never hangs up.
      if ((n == 0 || !would_block(errno)) && listen) {
        spdlog::info("sim: host disconnected");
        data.reset();
        return false;
      }
      return true;
    }
  }

  void write_host() {
    while (pending() != 0) {
      const ssize_t n = ::write(data.get(), queued.data() + sent, pending());
      if (n <= 0) break;
      sent += static_cast<std::size_t>(n);
    }
    // Sent bytes leave the front once they are half the vector: amortised O(1) per byte, where
    // an erase per write would move the whole (up to 16 MiB) queue each time.
    if (sent == queued.size()) {
      queued.clear();
      sent = 0;
    } else if (sent > queued.size() / 2) {
      queued.erase(queued.begin(), queued.begin() + static_cast<std::ptrdiff_t>(sent));
      sent = 0;
    }
  }
};

UnitStreamServer::UnitStreamServer(const UnitStreamOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->tcp = options.transport == UnitStreamOptions::Transport::kTcp;
  if (impl_->tcp)
    impl_->open_tcp(options.tcp_port);
  else
    impl_->open_pty(options.pty_symlink);
  impl_->max_queued = static_cast<std::size_t>(static_cast<double>(kMaxQueuedBytes) *
                                               std::clamp(options.time_scale, 1.0, kMaxQueueScale));
}

UnitStreamServer::~UnitStreamServer() = default;

const std::string& UnitStreamServer::description() const noexcept { return impl_->description; }
std::uint64_t UnitStreamServer::dropped_bytes() const noexcept { return impl_->dropped; }
std::size_t UnitStreamServer::queued_bytes() const noexcept { return impl_->pending(); }

void UnitStreamServer::send(std::span<const std::uint8_t> bytes) {
  Impl& m = *impl_;
  const std::size_t room = m.max_queued > m.pending() ? m.max_queued - m.pending() : 0;
  const std::size_t n = std::min(room, bytes.size());
  m.queued.insert(m.queued.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
  m.dropped += bytes.size() - n;
}

bool UnitStreamServer::line_up() const noexcept { return impl_->up; }

void UnitStreamServer::set_line_up(bool up) {
  Impl& m = *impl_;
  if (up == m.up) return;
  m.up = up;
  if (!up) {
    spdlog::info("sim: unit line down ({})", m.description);
    if (m.tcp) {
      m.reset_connection();
      m.listen.reset();
    } else {
      m.data.reset();
      m.pty_slave.reset();
    }
    return;
  }
  if (m.tcp)
    m.open_tcp(m.port);
  else
    m.open_pty(m.symlink);
  spdlog::info("sim: unit line back ({})", m.description);
}

void UnitStreamServer::wait_for_io(std::chrono::milliseconds timeout) {
  const Impl& m = *impl_;
  pollfd fds[2];
  nfds_t count = 0;
  if (m.listen) fds[count++] = {m.listen.get(), POLLIN, 0};
  if (m.data)
    fds[count++] = {m.data.get(), static_cast<short>(POLLIN | (m.pending() == 0 ? 0 : POLLOUT)), 0};
  if (::poll(fds, count, static_cast<int>(timeout.count())) < 0 && errno != EINTR)
    sys_error("poll");
}

void UnitStreamServer::service(rins_io::ByteSink& from_host) {
  Impl& m = *impl_;
  m.accept_host();
  if (!m.data) {
    m.dropped += m.pending();  // nobody connected: the bytes go nowhere
    m.queued.clear();
    m.sent = 0;
    return;
  }
  if (!m.read_host(from_host)) return;
  m.write_host();
}

}  // namespace hilt::sim
