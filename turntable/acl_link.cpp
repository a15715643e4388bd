#include "turntable/acl_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace hilt::turntable {
namespace {

// B.1: one message may hold up to 32768 characters each way.
constexpr std::uint32_t kMaxReplyBytes = 32768;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

speed_t speed_of(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    default:
      throw InputError(fmt::format("ACL serial: unsupported baud rate {}", baud));
  }
}

int open_tcp(const AclOptions& o, const std::string& what) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(o.host.c_str(), std::to_string(o.port).c_str(), &hints, &found);
      rc != 0)
    throw Error(fmt::format("{}: cannot resolve {}: {}", what, o.host, gai_strerror(rc)));
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    freeaddrinfo(found);
    throw Error(fmt::format("{}: socket: {}", what, std::strerror(errno)));
  }
  const int rc = ::connect(fd, found->ai_addr, found->ai_addrlen);
  const int err = errno;
  freeaddrinfo(found);
  if (rc != 0) {
    ::close(fd);
    throw Error(fmt::format("{}: connect: {}", what, std::strerror(err)));
  }
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

int open_serial(const AclOptions& o, const std::string& what) {
  const int fd = ::open(o.device.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw Error(fmt::format("{}: open: {}", what, std::strerror(errno)));
  termios tio{};
  if (tcgetattr(fd, &tio) == 0) {
    cfmakeraw(&tio);  // 8 data bits, no parity, 1 stop bit (TM-9411 section 4.1.1)
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
    tio.c_cflag |= CLOCAL | CREAD;
    tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF);
    const speed_t speed = speed_of(o.baud);
    cfsetispeed(&tio, speed);
    cfsetospeed(&tio, speed);
    tcsetattr(fd, TCSANOW, &tio);
  }
  return fd;
}

std::string printable(const std::string& message) {
  return message.size() > 80 ? message.substr(0, 77) + "..." : message;
}

}  // namespace

std::string describe(const AclOptions& o) {
  return o.transport == AclTransport::kTcp ? fmt::format("ACL TCP {}:{}", o.host, o.port)
                                           : fmt::format("ACL serial {} {} 8N1", o.device, o.baud);
}

AclLink::AclLink(AclOptions options)
    : options_(std::move(options)), description_(describe(options_)) {}

AclLink::~AclLink() { close(); }

void AclLink::open() {
  if (fd_ >= 0) return;
  fd_ = options_.transport == AclTransport::kTcp ? open_tcp(options_, description_)
                                                 : open_serial(options_, description_);
  ++opens_;
  // A serial line keeps what a late reply left in it: only silence proves it is gone.
  if (options_.transport == AclTransport::kSerial && opens_ > 1) drain_until_quiet();
}

void AclLink::close() noexcept {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
}

void AclLink::adopt(int fd) noexcept {
  close();
  fd_ = fd;
}

void AclLink::drain_until_quiet() noexcept {
  tcflush(fd_, TCIFLUSH);
  char scrap[512];
  for (;;) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(options_.response_timeout_s * 1000)) <= 0) return;
    if (::read(fd_, scrap, sizeof scrap) <= 0) return;
  }
}

void AclLink::write_all(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) {
      const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) throw Error(fmt::format("{}: write: {}", description_, std::strerror(errno)));
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(fmt::format("{}: send: {}", description_, std::strerror(errno)));
    done += static_cast<std::size_t>(n);
  }
}

struct ReplyTimeout {};

char AclLink::read_byte(double deadline_s) {
  char c = 0;
  read_exact(&c, 1, deadline_s);
  return c;
}

void AclLink::read_exact(char* out, std::size_t n, double deadline_s) {
  std::size_t done = 0;
  while (done < n) {
    const double left = deadline_s - now_s();
    if (left <= 0) throw ReplyTimeout{};
    pollfd p{fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, std::max(1, static_cast<int>(left * 1000)));
    if (rc < 0 && errno == EINTR) continue;
    if (rc == 0) throw ReplyTimeout{};
    const ssize_t got = ::read(fd_, out + done, n - done);
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (got <= 0)
      throw Error(fmt::format("{}: {}", description_,
                              got == 0 ? "connection closed by the controller"
                                       : std::string("read: ") + std::strerror(errno)));
    done += static_cast<std::size_t>(got);
  }
}

std::string AclLink::attempt(const std::string& message) {
  open();
  write_all(message + (options_.terminator == AclTerminator::kCrLf ? "\r\n" : "\n"));
  const double deadline = now_s() + options_.response_timeout_s;
  if (options_.framing == AclFraming::kLine) {
    std::string line;
    for (char c = read_byte(deadline); c != '\n'; c = read_byte(deadline)) {
      line += c;
      if (line.size() > kMaxReplyBytes)
        throw Error(fmt::format("{}: reply to '{}' longer than {} bytes without a line end",
                                description_, printable(message), kMaxReplyBytes));
    }
    while (!line.empty() && (line.back() == '\r' || line.back() == '\0')) line.pop_back();
    if (line == "OK" || message.find('?') != std::string::npos || message.rfind(":Read", 0) == 0)
      return line;
    // A command answers OK; a line framing has no error code, so anything else is the error text.
    throw AclError(-1, line, fmt::format("'{}' answered '{}'", printable(message), line));
  }
  unsigned char header[8];
  read_exact(reinterpret_cast<char*>(header), 8, deadline);
  auto word = [&](int at) {
    const unsigned char* b = header + at;
    return options_.byte_order == AclByteOrder::kLittle
               ? static_cast<std::uint32_t>(b[0] | b[1] << 8 | b[2] << 16 |
                                            static_cast<std::uint32_t>(b[3]) << 24)
               : static_cast<std::uint32_t>(static_cast<std::uint32_t>(b[0]) << 24 | b[1] << 16 |
                                            b[2] << 8 | b[3]);
  };
  const auto code = static_cast<std::int32_t>(word(0));
  const std::uint32_t length = word(4);
  if (length > kMaxReplyBytes) {
    close();  // the stream is out of step: nothing read from it can be trusted any more
    throw Error(fmt::format(
        "{}: reply to '{}' claims {} bytes (more than {}): check the station's framing and "
        "byte_order",
        description_, printable(message), length, kMaxReplyBytes));
  }
  std::string text(length, '\0');
  read_exact(text.data(), length, deadline);
  const std::size_t trailer = options_.trailer == AclTrailer::kCrLf   ? 2
                              : options_.trailer == AclTrailer::kNone ? 0
                                                                      : 1;
  char scrap[2];
  read_exact(scrap, trailer, deadline);
  // Tolerant: a length that counts a terminator, or a NUL-terminated text.
  while (!text.empty() && (text.back() == '\0' || text.back() == '\n' || text.back() == '\r'))
    text.pop_back();
  if (code != 0)
    throw AclError(code, text,
                   fmt::format("'{}' answered error {}: {}", printable(message), code, text));
  return text;
}

std::string AclLink::request(const std::string& message) {
  for (int attempt_no = 0;; ++attempt_no) {
    try {
      return attempt(message);
    } catch (const ReplyTimeout&) {
      close();
      if (attempt_no >= options_.retries)
        throw Error(fmt::format("{}: no reply to '{}' within {} s ({} attempts); link closed",
                                description_, printable(message), options_.response_timeout_s,
                                attempt_no + 1));
      spdlog::warn("turntable: {}: no reply to '{}' within {} s: reopening and asking again",
                   description_, printable(message), options_.response_timeout_s);
    } catch (const AclError&) {
      throw;
    } catch (const Error& e) {
      close();
      if (attempt_no >= options_.retries) throw;
      spdlog::warn("turntable: {}: reopening and asking again", e.what());
    }
  }
}

void AclLink::command(const std::string& message) {
  const std::string reply = request(message);
  if (reply != "OK")
    throw AclError(0, reply, fmt::format("'{}' answered '{}', not OK", printable(message), reply));
}

}  // namespace hilt::turntable
