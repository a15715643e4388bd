#include "turntable/sim/acl_server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "sim/turntable_model.hpp"

namespace hilt::turntable_sim {

using namespace hilt::turntable;  // the client's vocabulary: axes, limits, register maps
namespace {

using WallClock = std::chrono::steady_clock;
constexpr int kTickMs = 10;
constexpr int kErrUndefined = -113, kErrParameter = -222, kErrExecution = -200;

double seconds_since(WallClock::time_point t) {
  return std::chrono::duration<double>(WallClock::now() - t).count();
}

// The mnemonic tree the simulated controller knows (a subset of TM-8004-C's).
const std::map<std::string, std::vector<std::string>>& tree() {
  static const std::map<std::string, std::vector<std::string>> t = {
      {"", {"UTILITY", "STATUS", "INTERLOCK", "MODE", "DEMAND", "READ", "LIMIT"}},
      {"UTILITY", {"LOCKOUT"}},
      {"STATUS", {"MSG", "MSGCLR", "CSR", "STB"}},
      {"INTERLOCK", {"CLOSE", "OPEN", "RESET"}},
      {"MODE", {"OFF", "POSITION", "RATE"}},
      {"DEMAND", {"POSITION", "RATE"}},
      {"READ", {"POSITION", "RATE"}},
      {"LIMIT", {"ABSOLUTE", "RATE", "ACCELERATION"}},
  };
  return t;
}

struct Failure {
  int code;
  std::string text;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const std::size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

// Any leading part of a mnemonic names it (B.2); ":L:A" is Limit:Acceleration as the manual says.
std::string resolve(const std::string& node, const std::string& token) {
  const auto it = tree().find(node);
  if (it == tree().end()) throw Failure{kErrUndefined, "Undefined header " + token};
  const std::string t = upper(token);
  std::vector<std::string> hits;
  for (const std::string& child : it->second) {
    if (child == t) return child;
    if (child.rfind(t, 0) == 0) hits.push_back(child);
  }
  if (node == "LIMIT" && t == "A") return "ACCELERATION";
  if (hits.size() == 1) return hits.front();
  throw Failure{kErrUndefined, (hits.empty() ? "Undefined header " : "Ambiguous header ") + token};
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = s.find(sep, start);
    out.push_back(s.substr(start, end - start));
    if (end == std::string::npos) return out;
    start = end + 1;
  }
}

double number(const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(trim(s), &used);
    if (used != trim(s).size() || !std::isfinite(v)) throw std::invalid_argument("");
    return v;
  } catch (const std::exception&) {
    throw Failure{-104, "Data type error: '" + trim(s) + "'"};
  }
}

struct Client {
  int fd = -1;
  std::string in;
};

}  // namespace

class AclServer::Impl {
 public:
  Impl(ModelAccess access, AclServerOptions options)
      : access_(std::move(access)), options_(std::move(options)) {
    with_model([&] {
      for (int k = 0; k < 3; ++k) {
        const sim::AxisLimits f = factory(k);
        axes_[static_cast<std::size_t>(k)].rate_p = f.max_rate_dps;
        axes_[static_cast<std::size_t>(k)].acc_p = f.max_accel_dps2;
        axes_[static_cast<std::size_t>(k)].acc_r = f.max_accel_dps2;
      }
      scan();
    });
  }
  ~Impl() { stop(); }

  template <class F>
  void with_model(F body) {
    access_([&](sim::TurntableModel& model, double t_s) {
      model_ = &model;
      t_ = t_s;
      body();
      model_ = nullptr;
    });
  }

  void start_tcp() {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(options_.port));
    if (inet_pton_loopback(a) != 1 ||
        ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listen_fd_, 8) != 0)
      throw Error(fmt::format("sim ACL controller: cannot listen on {}:{}: {}", options_.address,
                              options_.port, std::strerror(errno)));
    socklen_t len = sizeof a;
    getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
    spdlog::info("sim table: ACL server on {}:{} ({} replies)", options_.address, port_,
                 options_.framing == AclFraming::kLine ? "line" : "prefixed");
  }

  void start_serial(int fd) {
    serial_fd_ = fd;
    clients_.push_back({fd, ""});
    thread_ = std::thread([this] { serve(); });
  }

  void stop() noexcept {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    for (const Client& c : clients_)
      if (c.fd != serial_fd_) ::close(c.fd);
    clients_.clear();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    listen_fd_ = -1;
  }

  std::array<AxisView, 3> view() const {
    std::lock_guard lock(mutex_);
    std::array<AxisView, 3> out{};
    for (std::size_t k = 0; k < 3; ++k)
      out[k] = {axes_[k].mode, axes_[k].servoed, axes_[k].faulted};
    return out;
  }
  bool lockout() const {
    std::lock_guard lock(mutex_);
    return lockout_;
  }
  void trip(int axis, const std::string& text) {
    std::lock_guard lock(mutex_);
    with_model([&] { trip_locked(axis - 1, text); });
  }
  void take_as_foreign_host(char mode) {
    std::lock_guard lock(mutex_);
    lockout_ = true;
    with_model([&] {
      for (int k = 0; k < 3; ++k) {
        Axis& a = axes_[static_cast<std::size_t>(k)];
        a.servoed = true;
        a.mode = mode;
        a.pos_demand = model_->axis(k, t_).angle_deg;
        apply(k);
      }
    });
  }

  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> reboots_{0};
  int port_ = 0;

 private:
  struct Axis {
    char mode = 'O';
    bool servoed = false;
    bool faulted = false;
    double pos_demand = 0;
    double rate_demand = 0;
    double rate_p = 0, acc_p = 0, acc_r = 0;  // profile limits (Position rate/acc, Rate acc)
    // Ring-down after a position profile ends (the drill's settle_s, overshoot_deg).
    bool settle_armed = false;
    std::optional<WallClock::time_point> settle_since;
    // What the last scan read.
    double read_pos = 0, read_rate = 0;
    bool profile_done = false;
  };

  sim::AxisLimits factory(int k) const {
    sim::AxisLimits f = model_->limits()[static_cast<std::size_t>(k)];
    const double override_dps = options_.factory_rate_dps[static_cast<std::size_t>(k)];
    if (override_dps > 0) f.max_rate_dps = std::min(f.max_rate_dps, override_dps);
    return f;
  }

  int inet_pton_loopback(sockaddr_in& a) {
    return ::inet_pton(AF_INET, options_.address.c_str(), &a.sin_addr);
  }

  void serve() {
    auto last_tick = WallClock::now();
    while (!stop_) {
      std::vector<pollfd> fds;
      const bool down = down_until_ && WallClock::now() < *down_until_;
      if (!down && listen_fd_ >= 0) fds.push_back({listen_fd_, POLLIN, 0});
      if (!down)
        for (const Client& c : clients_) fds.push_back({c.fd, POLLIN, 0});
      ::poll(fds.data(), fds.size(), kTickMs);
      if (seconds_since(last_tick) * 1000 >= kTickMs || fds.empty()) {
        last_tick = WallClock::now();
        tick();
      }
      if (down) continue;
      for (const pollfd& p : fds) {
        if (!(p.revents & (POLLIN | POLLHUP | POLLERR))) continue;
        if (p.fd == listen_fd_) {
          const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
          if (fd >= 0) clients_.push_back({fd, ""});
          continue;
        }
        read_client(p.fd);
      }
      clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                    [](const Client& c) { return c.fd < 0; }),
                     clients_.end());
    }
  }

  void read_client(int fd) {
    auto it =
        std::find_if(clients_.begin(), clients_.end(), [&](const Client& c) { return c.fd == fd; });
    if (it == clients_.end()) return;
    char buf[4096];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) {
      if (fd != serial_fd_) {
        ::close(fd);
        it->fd = -1;
      }
      return;
    }
    it->in.append(buf, static_cast<std::size_t>(n));
    for (;;) {
      const std::size_t end = it->in.find_first_of(std::string("\n\0", 2));
      if (end == std::string::npos) break;
      std::string message = trim(it->in.substr(0, end));
      it->in.erase(0, end + 1);
      if (message.empty()) continue;
      answer(fd, message);
      if (down_until_) return;  // a restart in the middle: nothing more is read
    }
  }

  void answer(int fd, const std::string& message) {
    ++requests_;
    int code = 0;
    std::string text;
    bool is_command = message.find('?') == std::string::npos;
    {
      std::lock_guard lock(mutex_);
      with_model([&] {
        refresh();
        try {
          text = run_message(message);
        } catch (const Failure& f) {
          code = f.code;
          text = f.text;
          errors_.push_back(fmt::format("{},\"{}\"", f.code, f.text));
        }
      });
    }
    const ControllerDrills& d = options_.drills;
    if (is_command && d.lose_write_reply_every > 0 &&
        ++commands_ % static_cast<std::uint64_t>(d.lose_write_reply_every) == 0) {
      spdlog::debug("sim table: ACL '{}' executed, reply dropped (drill)", message);
      return;
    }
    double delay = d.jitter_s > 0 ? std::uniform_real_distribution<double>(0, d.jitter_s)(rng_) : 0;
    if (d.late_every > 0 && ++replies_ % static_cast<std::uint64_t>(d.late_every) == 0)
      delay += d.late_s;
    if (delay > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    std::string out;
    if (options_.framing == AclFraming::kPrefixed) {
      const auto c = static_cast<std::uint32_t>(code);
      const auto n = static_cast<std::uint32_t>(text.size());
      const unsigned char header[8] = {
          static_cast<unsigned char>(c),       static_cast<unsigned char>(c >> 8),
          static_cast<unsigned char>(c >> 16), static_cast<unsigned char>(c >> 24),
          static_cast<unsigned char>(n),       static_cast<unsigned char>(n >> 8),
          static_cast<unsigned char>(n >> 16), static_cast<unsigned char>(n >> 24)};
      out.assign(reinterpret_cast<const char*>(header), 8);
      out += text;
    } else {
      out = (code != 0 ? fmt::format("{},{}", code, text) : text) + "\n";
    }
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t w = fd == serial_fd_
                            ? ::write(fd, out.data() + done, out.size() - done)
                            : ::send(fd, out.data() + done, out.size() - done, MSG_NOSIGNAL);
      if (w <= 0) return;
      done += static_cast<std::size_t>(w);
    }
  }

  std::string fmt_number(double v) const { return fmt::format("{:.{}f}", v, options_.decimals); }
  std::string fmt_position(double deg) const {
    double p = std::fmod(deg, 360.0);
    if (p < 0) p += 360.0;
    if (options_.range_pm180 && p > 180.0) p -= 360.0;
    std::string s = fmt_number(p);
    if (!options_.range_pm180 && s.rfind("360", 0) == 0) s = fmt_number(0);
    return s;
  }

  std::string run_message(const std::string& message) {
    std::string node;
    std::vector<std::string> results;
    for (std::string unit : split(message, ';')) {
      unit = trim(unit);
      if (unit.empty()) continue;
      if (unit[0] == '*') {
        const std::string head = upper(split(unit, ' ')[0]);
        if (head == "*IDN?")
          results.push_back(options_.idn);
        else if (head == "*STB?")
          results.push_back(std::to_string(stb()));
        else if (head == "*CLS")
          errors_.clear();
        else
          throw Failure{kErrUndefined, "Undefined header " + head};
        continue;
      }
      const std::size_t space = unit.find_first_of(" \t");
      std::string header = unit.substr(0, space);
      const std::string data = space == std::string::npos ? "" : trim(unit.substr(space));
      if (header.find(',') != std::string::npos)
        throw Failure{-103, "Invalid separator in '" + unit + "'"};
      const bool query = !header.empty() && header.back() == '?';
      if (query) header.pop_back();
      const bool absolute = header[0] == ':' || node.empty();
      if (header[0] == ':') header.erase(0, 1);
      std::string at = absolute ? "" : node;
      std::string path;
      for (const std::string& token : split(header, ':')) {
        if (token.empty()) throw Failure{-102, "Syntax error in '" + unit + "'"};
        const std::string name = resolve(at, token);
        path = path.empty() ? (at.empty() ? name : at + ":" + name) : path + ":" + name;
        node = at;
        at = name;
      }
      std::vector<std::string> args;
      if (!data.empty())
        for (const std::string& a : split(data, ',')) args.push_back(trim(a));
      if (std::optional<std::string> out = execute(path, query, args)) results.push_back(*out);
      // The parser stays at the node above the unit's last mnemonic (B.2).
      node = path.find(':') == std::string::npos ? "" : path.substr(0, path.rfind(':'));
    }
    if (results.empty()) return "OK";
    std::string out;
    for (const std::string& r : results) out += (out.empty() ? "" : ";") + r;
    return out;
  }

  int axis_arg(const std::vector<std::string>& args, std::size_t i) {
    if (args.size() <= i) throw Failure{-109, "Missing parameter"};
    const std::string& a = args[i];
    if (a.size() != 1 || a[0] < '1' || a[0] > '3')
      throw Failure{kErrParameter, "PARAMETER OUT OF RANGE: axis " + a};
    return a[0] - '1';
  }

  std::optional<std::string> execute(const std::string& path, bool query,
                                     const std::vector<std::string>& args) {
    auto axis = [&](std::size_t i) -> Axis& {
      return axes_[static_cast<std::size_t>(axis_arg(args, i))];
    };
    if (path == "UTILITY:LOCKOUT") {
      if (query) return lockout_ ? "ON" : "OFF";
      if (args.empty()) throw Failure{-109, "Missing parameter"};
      lockout_ = upper(args[0]) == "ON";
      return std::nullopt;
    }
    if (path == "STATUS:MSG" && query) {
      std::string out;
      for (const std::string& e : errors_) out += (out.empty() ? "" : ";") + e;
      errors_.clear();
      return out;
    }
    if (path == "STATUS:MSGCLR") {
      errors_.clear();
      return std::nullopt;
    }
    if (path == "STATUS:STB" && query) return std::to_string(stb());
    if (path == "STATUS:CSR" && query) {
      if (args.empty()) throw Failure{-109, "Missing parameter"};
      const std::string reg = upper(args[0]);
      int value = -1;
      for (int k = 0; k < 3; ++k) {
        const Axis& a = axes_[static_cast<std::size_t>(k)];
        if (reg == fmt::format("A{}DYN", k + 1))
          value = a.profile_done ? (a.mode == 'P' ? 1 << 8 : a.mode == 'R' ? 1 << 9 : 0) : 0;
        if (reg == fmt::format("A{}STATE", k + 1))
          value = (a.mode == 'P'   ? 0
                   : a.mode == 'R' ? 1
                                   : 6) |
                  (a.servoed ? 1 << 4 : 0) | (a.faulted ? (1 << 7) | (1 << 8) : 0);
      }
      if (reg == "SUP0" || reg == "SUP")
        value = (1 << 1) | (lockout_ ? 1 << 2 : 0) | (errors_.empty() ? 1 << 13 : 0);
      if (value < 0) throw Failure{kErrParameter, "Unknown register " + reg};
      if (args.size() > 1) return std::to_string((value >> static_cast<int>(number(args[1]))) & 1);
      return std::to_string(value);
    }
    if (path == "INTERLOCK" && query) {
      const Axis& a = axis(0);
      return a.faulted ? "Fault" : a.servoed ? "Close" : "Open";
    }
    if (path == "INTERLOCK:CLOSE") {
      const int k = axis_arg(args, 0);
      Axis& a = axes_[static_cast<std::size_t>(k)];
      if (a.faulted)
        throw Failure{kErrExecution, fmt::format("Axis {} faulted: :Interlock:Reset first", k + 1)};
      if (!a.servoed) {
        a.servoed = true;
        a.pos_demand = model_->axis(k, t_).angle_deg;
        a.rate_demand = 0;
        apply(k);
      }
      return std::nullopt;
    }
    if (path == "INTERLOCK:OPEN") {
      const int k = axis_arg(args, 0);
      axes_[static_cast<std::size_t>(k)].servoed = false;
      apply(k);
      return std::nullopt;
    }
    if (path == "INTERLOCK:RESET") {
      for (Axis& a : axes_) a.faulted = false;  // with or without an axis: every faulted axis
      return std::nullopt;
    }
    if (path == "MODE" && query) {
      const char m = axis(0).mode;
      if (!options_.mode_words) return std::string(1, m);
      return m == 'P' ? "Position" : m == 'R' ? "Rate" : "Off";
    }
    if (path == "MODE:OFF" || path == "MODE:POSITION" || path == "MODE:RATE") {
      set_mode(axis_arg(args, 0), path[5]);
      return std::nullopt;
    }
    if (path == "DEMAND:POSITION") {
      const int k = axis_arg(args, 0);
      Axis& a = axes_[static_cast<std::size_t>(k)];
      if (query) return fmt_position(a.pos_demand);
      if (args.size() < 2) throw Failure{-109, "Missing parameter"};
      a.pos_demand = number(args[1]);
      a.settle_armed = true;
      a.settle_since.reset();
      apply(k);
      return std::nullopt;
    }
    if (path == "DEMAND:RATE") {
      const int k = axis_arg(args, 0);
      Axis& a = axes_[static_cast<std::size_t>(k)];
      if (query) return fmt_number(a.rate_demand);
      if (args.size() < 2) throw Failure{-109, "Missing parameter"};
      a.rate_demand = number(args[1]);
      apply(k);
      return std::nullopt;
    }
    if (path == "READ:POSITION") return fmt_position(axis(0).read_pos);
    if (path == "READ:RATE") return fmt_number(axis(0).read_rate);
    if (path == "LIMIT:ABSOLUTE" && query) {
      const int k = axis_arg(args, 0);
      const sim::AxisLimits f = factory(k);
      return fmt::format("{},{},{},{},{},{}", fmt_number(f.max_rate_dps),
                         fmt_number(f.max_accel_dps2), fmt_number(10000.0), fmt_number(-180.0),
                         fmt_number(180.0), fmt_number(f.max_rate_dps * 1.1));
    }
    if ((path == "LIMIT:RATE" || path == "LIMIT:ACCELERATION") && !query) {
      // Legacy form, the mode first: :Limit:Rate P,1,120.0 (B.9).
      if (args.size() < 3) throw Failure{-109, "Missing parameter"};
      const char mode = upper(args[0]).empty() ? '?' : upper(args[0])[0];
      const int k = axis_arg(args, 1);
      Axis& a = axes_[static_cast<std::size_t>(k)];
      const sim::AxisLimits f = factory(k);
      const double v = number(args[2]);
      if (!(v > 0)) throw Failure{kErrParameter, "PARAMETER OUT OF RANGE: limit " + args[2]};
      if (path == "LIMIT:RATE" && mode == 'P') a.rate_p = std::min(v, f.max_rate_dps);
      if (path == "LIMIT:ACCELERATION" && mode == 'P') a.acc_p = std::min(v, f.max_accel_dps2);
      if (path == "LIMIT:ACCELERATION" && mode == 'R') a.acc_r = std::min(v, f.max_accel_dps2);
      return std::nullopt;
    }
    throw Failure{kErrUndefined, "Undefined header " + path + (query ? "?" : "")};
  }

  void set_mode(int k, char mode) {
    Axis& a = axes_[static_cast<std::size_t>(k)];
    if (a.mode != mode) {
      if (mode == 'P') a.pos_demand = model_->axis(k, t_).angle_deg;  // hold where it is
      if (mode == 'R') a.rate_demand = 0;
      a.mode = mode;
      apply(k);
    }
  }

  // The model follows the axis's state: unservoed or Off brake to rest, Position profiles to the
  // demand, Rate ramps to it.
  void apply(int k) {
    Axis& a = axes_[static_cast<std::size_t>(k)];
    const sim::AxisLimits f = factory(k);
    try {
      if (!a.servoed || a.mode == 'O') {
        if (std::abs(model_->axis(k, t_).rate_dps) > 0 || model_->axis(k, t_).moving)
          model_->set_rate(k, 0, f.max_accel_dps2, t_);
      } else if (a.mode == 'P') {
        model_->move_to(k, a.pos_demand, a.rate_p, a.acc_p, t_);
      } else {
        model_->set_rate(k, std::clamp(a.rate_demand, -f.max_rate_dps, f.max_rate_dps), a.acc_r,
                         t_);
      }
    } catch (const Error& e) {
      throw Failure{kErrExecution, e.what()};
    }
  }

  int stb() const {
    int bits = 0;
    for (const Axis& a : axes_)
      if (a.faulted) bits |= 1;
    if (!errors_.empty()) bits |= 1 << 7;
    if (bits) bits |= 1 << 6;
    return bits;
  }

  void trip_locked(int k, const std::string& text) {
    Axis& a = axes_[static_cast<std::size_t>(k)];
    a.faulted = true;
    a.servoed = false;
    errors_.push_back(text);
    apply(k);
    spdlog::warn("sim table: ACL axis {}: {}", k + 1, text);
  }

  void tick() {
    std::lock_guard lock(mutex_);
    with_model([&] {
      const ControllerDrills& d = options_.drills;
      if (!fault_fired_ && d.fault_at_s >= 0 && t_ >= d.fault_at_s) {
        fault_fired_ = true;
        trip_locked(std::clamp(options_.fault_axis, 1, 3) - 1,
                    fmt::format("Axis {}: hardware interlock INTLK1 open (drive amplifier fault, "
                                "drill at rig time {} s)",
                                options_.fault_axis, d.fault_at_s));
      }
      if (!reboot_fired_ && d.reboot_at_s >= 0 && t_ >= d.reboot_at_s) {
        reboot_fired_ = true;
        restart_locked();
      }
      refresh();
    });
    if (down_until_ && WallClock::now() >= *down_until_) {
      down_until_.reset();
      spdlog::warn("sim table: ACL controller back after the restart (lockout off, axes Off)");
    }
  }

  // A controller restart: power-up state, every connection reset, silent for reboot_s.
  void restart_locked() {
    lockout_ = false;
    errors_.clear();
    for (int k = 0; k < 3; ++k) {
      Axis& a = axes_[static_cast<std::size_t>(k)];
      a.mode = 'O';
      a.servoed = false;
      a.faulted = false;
      apply(k);
    }
    for (Client& c : clients_) {
      if (c.fd == serial_fd_) {
        c.in.clear();
        continue;
      }
      const linger hard{1, 0};
      setsockopt(c.fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
      ::close(c.fd);
      c.fd = -1;
    }
    down_until_ = WallClock::now() + std::chrono::duration_cast<WallClock::duration>(
                                         std::chrono::duration<double>(options_.drills.reboot_s));
    ++reboots_;
    spdlog::warn("sim table: ACL controller restarting, silent for {} s", options_.drills.reboot_s);
  }

  // Once per scan (every request when the scan is 0).
  void refresh() {
    const double scan_s = options_.drills.scan_s;
    if (scan_s > 0 && last_scan_ && seconds_since(*last_scan_) < scan_s) return;
    last_scan_ = WallClock::now();
    scan();
  }

  void scan() {
    const ControllerDrills& d = options_.drills;
    for (int k = 0; k < 3; ++k) {
      Axis& a = axes_[static_cast<std::size_t>(k)];
      const sim::AxisState s = model_->axis(k, t_);
      a.read_pos = s.angle_deg;
      a.read_rate = s.rate_dps;
      a.profile_done = a.mode == 'P' && s.in_position;
      if (a.mode == 'R') {
        const sim::ProfileSample p = model_->sample(k, t_);
        a.profile_done =
            std::abs(p.rate_dps - a.rate_demand) < 1e-9 && std::abs(p.accel_dps2) < 1e-12;
      }
      // The profiler is done; the feedback still rings (B.10: profile complete is command state).
      if (a.mode == 'P' && a.settle_armed && d.settle_s > 0 && s.in_position) {
        if (!a.settle_since) a.settle_since = WallClock::now();
        const double x = seconds_since(*a.settle_since) / d.settle_s;
        if (x >= 1) {
          a.settle_armed = false;
        } else {
          constexpr double kPi = 3.14159265358979323846;
          constexpr double kDecay = 4.0, kHalfCycles = 3.0;
          const double envelope = d.overshoot_deg * std::exp(-kDecay * x);
          a.read_pos =
              std::fmod(s.angle_deg + envelope * std::cos(kHalfCycles * kPi * x) + 360.0, 360.0);
          a.read_rate = -envelope / d.settle_s *
                        (kDecay * std::cos(kHalfCycles * kPi * x) +
                         kHalfCycles * kPi * std::sin(kHalfCycles * kPi * x));
        }
      }
    }
  }

  ModelAccess access_;
  AclServerOptions options_;
  mutable std::mutex mutex_;
  sim::TurntableModel* model_ = nullptr;
  double t_ = 0;
  std::array<Axis, 3> axes_{};
  bool lockout_ = false;
  std::deque<std::string> errors_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int listen_fd_ = -1;
  int serial_fd_ = -1;
  std::vector<Client> clients_;
  std::optional<WallClock::time_point> last_scan_;
  std::optional<WallClock::time_point> down_until_;
  bool fault_fired_ = false, reboot_fired_ = false;
  std::uint64_t commands_ = 0, replies_ = 0;
  std::mt19937_64 rng_{1};
};

AclServer::AclServer(ModelAccess access, AclServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(access), std::move(options))) {}
AclServer::~AclServer() = default;
void AclServer::start_tcp() { impl_->start_tcp(); }
void AclServer::start_serial(int fd) { impl_->start_serial(fd); }
void AclServer::stop() noexcept { impl_->stop(); }
int AclServer::port() const noexcept { return impl_->port_; }
std::array<AclServer::AxisView, 3> AclServer::axes() const { return impl_->view(); }
bool AclServer::lockout() const { return impl_->lockout(); }
std::uint64_t AclServer::requests() const noexcept { return impl_->requests_; }
std::uint64_t AclServer::reboots() const noexcept { return impl_->reboots_; }
void AclServer::trip(int axis, const std::string& text) { impl_->trip(axis, text); }
void AclServer::take_as_foreign_host(char mode) { impl_->take_as_foreign_host(mode); }

}  // namespace hilt::turntable_sim
