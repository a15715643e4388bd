#include "turntable/acl_keeper.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"

namespace hilt::turntable {
namespace {

constexpr char kReady = 'R', kLink = 'L', kStandDown = 'Q';
constexpr int kChannelFd = 3;
constexpr double kReadyTimeoutS = 5.0;
// After Off, the interlocks open once every axis has come to rest (or after this long).
constexpr double kRestWaitS = 10.0;
constexpr double kRestRateDps = 0.5;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool send_byte(int channel, char what, int fd = -1) noexcept {
  iovec io{&what, 1};
  msghdr msg{};
  msg.msg_iov = &io;
  msg.msg_iovlen = 1;
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
  if (fd >= 0) {
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    cmsghdr* c = CMSG_FIRSTHDR(&msg);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(sizeof(int));
    std::memcpy(CMSG_DATA(c), &fd, sizeof fd);
  }
  return ::sendmsg(channel, &msg, MSG_NOSIGNAL) == 1;
}

// One message from the harness: its byte (0 at end-of-file) and a descriptor if it carried one.
char receive(int channel, int& fd) noexcept {
  char what = 0;
  iovec io{&what, 1};
  msghdr msg{};
  msg.msg_iov = &io;
  msg.msg_iovlen = 1;
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  ssize_t n;
  do n = ::recvmsg(channel, &msg, MSG_CMSG_CLOEXEC);
  while (n < 0 && errno == EINTR);
  if (n <= 0) return 0;
  fd = -1;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_RIGHTS)
      std::memcpy(&fd, CMSG_DATA(c), sizeof fd);
  return what;
}

std::string self_program() {
  std::vector<char> buf(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) throw Error(std::string("keeper: /proc/self/exe: ") + std::strerror(errno));
  return std::string(buf.data(), static_cast<std::size_t>(n));
}

std::string axes_message(const AclOptions& o, const char* unit) {
  std::string m;
  for (int n : o.axes) {
    if (n <= 0) continue;
    m += m.empty() ? fmt::format(":{} {}", unit, n) : fmt::format(";:{} {}", unit, n);
  }
  return m;
}

void record(const AclOptions& o, const std::string& line) {
  spdlog::warn("keeper: {}", line);
  if (o.keeper_record.empty()) return;
  std::ofstream out(o.keeper_record, std::ios::app);
  out << line << '\n';
}

// Off, then (at rest) interlocks open, then the lockout off; each step tried even if one failed.
void safe_the_table(const AclOptions& options, int link_fd, pid_t parent) {
  const double t0 = now_s();
  AclOptions o = options;
  o.retries = 3;
  AclLink link(o);
  if (link_fd >= 0) {
    link.adopt(link_fd);
    // What the harness's last request left on the link (a reply it did not read) goes first.
    char scrap[512];
    const double until = now_s() + 0.3;
    for (pollfd p{link_fd, POLLIN, 0}; now_s() < until && ::poll(&p, 1, 50) > 0;)
      if (::read(link_fd, scrap, sizeof scrap) <= 0) break;
  }
  std::string off = "failed", opened = "failed", lockout = "failed";
  double off_ms = -1;
  try {
    link.command(axes_message(o, "Mode:Off"));
    off_ms = (now_s() - t0) * 1000;
    off = fmt::format("every axis Off after {:.0f} ms", off_ms);
  } catch (const std::exception& e) {
    off = std::string("Off failed: ") + e.what();
  }
  try {
    std::string rates;
    for (int n : o.axes)
      if (n > 0) rates += fmt::format("{}:Read:Rate? {}", rates.empty() ? "" : ";", n);
    const double until = now_s() + kRestWaitS;
    while (now_s() < until) {
      bool rest = true;
      for (const std::string& r : split_results(link.request(rates)))
        rest = rest && std::abs(parse_acl_number(r, "keeper: rate")) < kRestRateDps;
      if (rest) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  } catch (const std::exception&) {
  }
  try {
    link.command(axes_message(o, "Interlock:Open"));
    opened = "interlocks open";
  } catch (const std::exception& e) {
    opened = std::string("Interlock:Open failed: ") + e.what();
  }
  try {
    link.command(":Utility:Lockout OFF");
    lockout = "lockout off";
  } catch (const std::exception& e) {
    lockout = std::string("lockout off failed: ") + e.what();
  }
  record(o, fmt::format("hilt (pid {}) ended without a safe stop; {}, {}, {} ({})", parent, off,
                        opened, lockout, describe(o)));
}

}  // namespace

std::string keeper_arguments(const AclOptions& o) {
  std::ostringstream s;
  s << "transport=" << (o.transport == AclTransport::kTcp ? "tcp" : "serial") << "\n"
    << "host=" << o.host << "\nport=" << o.port << "\ndevice=" << o.device << "\nbaud=" << o.baud
    << "\nframing=" << (o.framing == AclFraming::kLine ? "line" : "prefixed")
    << "\nbyte_order=" << (o.byte_order == AclByteOrder::kBig ? "big" : "little")
    << "\ntrailer=" << static_cast<int>(o.trailer)
    << "\nterminator=" << (o.terminator == AclTerminator::kLf ? "lf" : "crlf")
    << "\ntimeout=" << o.response_timeout_s << "\naxes=" << o.axes[0] << "," << o.axes[1] << ","
    << o.axes[2] << "\nrecord=" << o.keeper_record << "\n";
  return s.str();
}

AclOptions parse_keeper_arguments(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  AclOptions o;
  try {
    o.transport = kv["transport"] == "serial" ? AclTransport::kSerial : AclTransport::kTcp;
    o.host = kv["host"];
    o.port = std::stoi(kv["port"]);
    o.device = kv["device"];
    o.baud = std::stoi(kv["baud"]);
    o.framing = kv["framing"] == "line" ? AclFraming::kLine : AclFraming::kPrefixed;
    o.byte_order = kv["byte_order"] == "big" ? AclByteOrder::kBig : AclByteOrder::kLittle;
    o.trailer = static_cast<AclTrailer>(std::stoi(kv["trailer"]));
    o.terminator = kv["terminator"] == "lf" ? AclTerminator::kLf : AclTerminator::kCrLf;
    o.response_timeout_s = std::stod(kv["timeout"]);
    std::sscanf(kv["axes"].c_str(), "%d,%d,%d", &o.axes[0], &o.axes[1], &o.axes[2]);
    o.keeper_record = kv["record"];
  } catch (const std::exception& e) {
    throw InputError(std::string("keeper: bad arguments: ") + e.what());
  }
  return o;
}

AclKeeper::AclKeeper(const AclOptions& options, int link_fd) {
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, sv) != 0)
    throw Error(std::string("keeper: socketpair: ") + std::strerror(errno));
  const std::string program =
      options.keeper_program.empty() ? self_program() : options.keeper_program;
  const std::string args = keeper_arguments(options);
  const std::string parent = std::to_string(::getpid());
  const char* argv[] = {program.c_str(), "keeper",       "--options", args.c_str(),
                        "--parent",      parent.c_str(), nullptr};
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(sv[0]);
    ::close(sv[1]);
    throw Error(std::string("keeper: fork: ") + std::strerror(errno));
  }
  if (pid == 0) {  // only async-signal-safe calls until exec
    ::dup2(sv[1], kChannelFd);
    ::close_range(kChannelFd + 1, ~0U, 0);
    ::setsid();
    ::execv(program.c_str(), const_cast<char* const*>(argv));
    ::_exit(127);
  }
  ::close(sv[1]);
  channel_ = sv[0];
  pid_ = pid;
  pollfd p{channel_, POLLIN, 0};
  int unused = -1;
  if (::poll(&p, 1, static_cast<int>(kReadyTimeoutS * 1000)) <= 0 ||
      receive(channel_, unused) != kReady) {
    ::close(channel_);
    channel_ = -1;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    throw Error("keeper: " + program + " keeper did not start");
  }
  hand_link(link_fd);
}

AclKeeper::~AclKeeper() { stand_down(); }

void AclKeeper::hand_link(int link_fd) noexcept {
  if (channel_ >= 0 && link_fd >= 0) send_byte(channel_, kLink, link_fd);
}

void AclKeeper::stand_down() noexcept {
  if (channel_ < 0) return;
  send_byte(channel_, kStandDown);
  ::close(channel_);
  channel_ = -1;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
}

int run_acl_keeper(const AclOptions& options, int channel_fd) {
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGHUP, SIG_IGN);
  ::signal(SIGPIPE, SIG_IGN);
  const pid_t parent = ::getppid();
  if (!send_byte(channel_fd, kReady)) return 2;
  int link_fd = -1;
  for (;;) {
    int fd = -1;
    const char what = receive(channel_fd, fd);
    if (what == kLink && fd >= 0) {
      if (link_fd >= 0) ::close(link_fd);
      link_fd = fd;
      continue;
    }
    if (what == kStandDown) return 0;
    if (what == 0) break;  // the harness is gone
  }
  safe_the_table(options, link_fd, parent);
  return 0;
}

}  // namespace hilt::turntable
