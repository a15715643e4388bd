// libFuzzer target: what an ACL controller (ACUTROL3000, docs/turntable.md) sends, as hilt's ACL
// driver reads it. Byte 0 chooses the station's reading of the replies -- bit 0 the framing
// (prefixed: the 8-byte header, code and length; line: up to LF), bit 1 the header's byte order,
// bits 2-3 the trailer after a prefixed text (none, LF, CR LF, NUL) -- bit 6 the axes (three, or
// outer and inner), and bits 4-5 what reads the rest of the input:
//   0: the reply decoding (split_results, parse_acl_number, _mode, _interlock) on it as text;
//      each result parses or throws hilt::Error with a message; a number printed back parses to
//      the same number; a mode's name parses to that mode;
//   1, 2: AclLink's framing, one query (1) or one command (2), the input being what the
//      controller sent (a socket pair); the outcome (the text, AclError with its code and text,
//      or Error) must be what the framing rules, written again here, say;
//   3: the whole driver (AclTurntable: connect, identify, status, the factory limits) over
//      loopback TCP to a server here that sends the input as the controller's replies and then
//      closes: a reading within the ranges the driver promises, or a hilt::Error with a message.
// Nothing here can reach a table: the only controller is this file's own server.
#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

#include "core/error.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"
#include "turntable/acl_turntable.hpp"

namespace {

using namespace hilt::turntable;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

void check_message(const std::exception& e) { check(*e.what() != '\0', "an error without text"); }

AclOptions options_of(std::uint8_t choice) {
  AclOptions o;
  o.framing = (choice & 1) ? AclFraming::kLine : AclFraming::kPrefixed;
  o.byte_order = (choice & 2) ? AclByteOrder::kBig : AclByteOrder::kLittle;
  static constexpr AclTrailer kTrailers[4] = {AclTrailer::kNone, AclTrailer::kLf, AclTrailer::kCrLf,
                                              AclTrailer::kNul};
  o.trailer = kTrailers[(choice >> 2) & 3];
  if (choice & 0x40) o.axes = {1, 0, 2};
  o.retries = 0;  // one attempt: the input is the controller's only answer
  o.response_timeout_s = 5.0;
  o.keeper = false;
  return o;
}

// --- 0: the decoding functions ---------------------------------------------------------------

void decode_text(std::string_view text) {
  for (const char separator : {';', ','}) {
    const std::vector<std::string> results = split_results(text, separator);
    check(!results.empty(), "split_results returned nothing");
    for (const std::string& r : results) {
      check(r.find(separator) == std::string::npos, "a result holds its separator");
      try {
        const double v = parse_acl_number(r, "fuzz");
        check(std::isfinite(v), "a number that is not finite");
        check(parse_acl_number(fmt::format("{}", v), "again") == v, "a number does not round trip");
      } catch (const hilt::Error& e) {
        check_message(e);
      }
      try {
        const AclMode m = parse_acl_mode(r, "fuzz");
        if (m != AclMode::kOther)
          check(parse_acl_mode(to_string(m), "again") == m, "a mode's name");
      } catch (const hilt::Error& e) {
        check_message(e);
      }
      try {
        parse_acl_interlock(r, "fuzz");
      } catch (const hilt::Error& e) {
        check_message(e);
      }
    }
  }
}

// --- 1, 2: the link's framing -----------------------------------------------------------------

struct Outcome {
  enum Kind { kText, kAclError, kError } kind;
  std::string text;
  int code = 0;
};

std::string strip(std::string s, std::string_view chars) {
  while (!s.empty() && chars.find(s.back()) != std::string_view::npos) s.pop_back();
  return s;
}

// The reply as the framing rules (docs/turntable.md "ACL: choices") say it must be read.
Outcome expected(const AclOptions& o, const std::string& in, bool query) {
  if (o.framing == AclFraming::kLine) {
    const std::size_t end = in.find('\n');
    if (end == std::string::npos || end > 32768) return {Outcome::kError, {}};
    const std::string line = strip(in.substr(0, end), std::string_view("\r\0", 2));
    if (query || line == "OK") return {Outcome::kText, line};
    return {Outcome::kAclError, line, -1};
  }
  if (in.size() < 8) return {Outcome::kError, {}};
  auto word = [&](std::size_t at) {
    std::uint32_t w = 0;
    for (int i = 0; i < 4; ++i) {
      const auto b = static_cast<std::uint8_t>(in[at + static_cast<std::size_t>(i)]);
      w |= o.byte_order == AclByteOrder::kLittle ? std::uint32_t{b} << (8 * i)
                                                 : std::uint32_t{b} << (8 * (3 - i));
    }
    return w;
  };
  const auto code = static_cast<std::int32_t>(word(0));
  const std::uint32_t length = word(4);
  const std::size_t trailer = o.trailer == AclTrailer::kCrLf   ? 2
                              : o.trailer == AclTrailer::kNone ? 0
                                                               : 1;
  if (length > 32768 || 8 + length + trailer > in.size()) return {Outcome::kError, {}};
  const std::string text = strip(in.substr(8, length), std::string_view("\0\n\r", 3));
  if (code != 0) return {Outcome::kAclError, text, code};
  if (query || text == "OK") return {Outcome::kText, text};
  return {Outcome::kAclError, text, 0};
}

void frame_reply(const AclOptions& o, const std::string& in, bool query) {
  int fds[2];
  check(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) == 0, "socketpair");
  std::size_t at = 0;
  while (at < in.size()) {
    const ssize_t n = ::send(fds[1], in.data() + at, in.size() - at, MSG_NOSIGNAL);
    check(n > 0, "the socket pair took less than the input");
    at += static_cast<std::size_t>(n);
  }
  ::shutdown(fds[1], SHUT_WR);  // all the controller says: then the connection ends
  AclLink link(o);
  link.adopt(fds[0]);
  Outcome got{Outcome::kText, {}};
  try {
    if (query)
      got.text = link.request("*STB?;:Read:Position? 1");
    else
      link.command(":Utility:Lockout ON");
  } catch (const AclError& e) {
    check_message(e);
    got = {Outcome::kAclError, e.reply(), e.code()};
  } catch (const hilt::Error& e) {
    check_message(e);
    got = {Outcome::kError, {}};
  }
  ::close(fds[1]);
  const Outcome want = expected(o, in, query);
  if (!query && want.kind == Outcome::kText) got.text = want.text;  // command() returns nothing
  check(got.kind == want.kind, "the reply's outcome is not what its framing says");
  check(got.text == want.text && got.code == want.code, "the reply's text or code");
}

// --- 3: the whole driver over loopback TCP -----------------------------------------------------

// Serves each input's bytes as the controller's replies on the first connection after load(),
// then closes it; later connections are closed at once.
class ControllerServer {
 public:
  ControllerServer() {
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    check(::bind(listen_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
              ::listen(listen_, 8) == 0,
          "cannot listen on loopback");
    socklen_t len = sizeof addr;
    ::getsockname(listen_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    std::thread([this] { serve(); }).detach();
  }
  int port() const { return port_; }
  void load(std::string bytes) {
    std::lock_guard lock(mutex_);
    pending_ = std::move(bytes);
  }

 private:
  void serve() {
    for (;;) {
      const int fd = ::accept(listen_, nullptr, nullptr);
      if (fd < 0) continue;
      std::string bytes;
      {
        std::lock_guard lock(mutex_);
        bytes.swap(pending_);
      }
      std::size_t at = 0;
      while (at < bytes.size()) {
        const ssize_t n = ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
        if (n <= 0) break;
        at += static_cast<std::size_t>(n);
      }
      ::shutdown(fd, SHUT_WR);
      char scrap[4096];
      for (;;) {  // the driver's requests, until it closes
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 10000) <= 0 || ::recv(fd, scrap, sizeof scrap, 0) <= 0) break;
      }
      ::close(fd);
    }
  }

  int listen_ = -1;
  int port_ = 0;
  std::mutex mutex_;
  std::string pending_;
};

void drive(AclOptions o, const std::string& in) {
  static ControllerServer* server = new ControllerServer();  // lives until the process ends
  server->load(in);
  o.host = "127.0.0.1";
  o.port = server->port();
  AclTurntable table(o);
  try {
    table.connect();
    const Identity id = table.identify();
    check(!id.description.empty(), "an identity without a description");
    const TurntableStatus s = table.status();
    for (int k = 0; k < kAxisCount; ++k) {
      const AxisStatus& a = s.axes[static_cast<std::size_t>(k)];
      check(a.position_deg >= 0 && a.position_deg < 360, "a position outside [0, 360)");
      check(std::isfinite(a.rate_dps), "a rate that is not finite");
    }
    check(s.fault == !s.fault_name.empty(), "a fault without a name, or a name without a fault");
    if (const auto limits = table.controller_limits())
      for (const AxisLimits& a : limits->axes)
        check(std::isfinite(a.max_rate_dps) && std::isfinite(a.max_accel_dps2), "factory limits");
  } catch (const hilt::Error& e) {
    check_message(e);
  }
  check(!table.enabled(), "the driver enabled a table it was not asked to");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);  // the driver's warnings on every refusal
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string in(reinterpret_cast<const char*>(data) + 1, size - 1);
  const AclOptions o = options_of(data[0]);
  switch ((data[0] >> 4) & 3) {
    case 0:
      decode_text(in);
      break;
    case 1:
    case 2:
      frame_reply(o, in, ((data[0] >> 4) & 3) == 1);
      break;
    case 3:
      drive(o, in);
      break;
  }
  return 0;
}
