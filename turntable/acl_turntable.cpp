#include "turntable/acl_turntable.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "core/angles.hpp"
#include "turntable/acl_keeper.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"
#include "turntable/faults.hpp"
#include "turntable/limits.hpp"
#include "turntable/register_map.hpp"

namespace hilt::turntable {
namespace {

constexpr int kStbInterlock = 1 << 0;     // *STB? bit 0: system interlocks / axis fault
constexpr int kStbErrorQueue = 1 << 7;    // *STB? bit 7: error queue not empty
constexpr int kDynPositionDone = 1 << 8;  // A<n>DYN bit 8: position profile complete
constexpr int kDynRateDone = 1 << 9;      // A<n>DYN bit 9: rate profile complete
constexpr double kRestRateDps = 0.01;
// Safe stop: the interlocks open once every axis is at rest after Off, or after this long.
constexpr double kStopRestRateDps = 0.5;
constexpr double kStopWaitS = 10.0;

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

bool lockout_on(const std::string& reply) {
  const std::string r = reply.substr(0, 2);
  return r == "ON" || r == "on" || r == "On" || reply == "1";
}

}  // namespace

class AclTurntable::Impl {
 public:
  explicit Impl(AclOptions o)
      : options(std::move(o)), link(options), description(describe(options)) {
    for (int k = 0; k < kAxisCount; ++k)
      if (options.axes[static_cast<std::size_t>(k)] > 0) present.push_back(k);
  }

  // One message and its reply; the keeper gets the link again whenever it was reopened.
  std::string request(const std::string& message) {
    std::string reply = link.request(message);
    hand_link_if_reopened();
    return reply;
  }
  void command(const std::string& message) {
    link.command(message);
    hand_link_if_reopened();
  }
  void hand_link_if_reopened() {
    if (link.opens() != opens_handed && keeper) keeper->hand_link(link.fd());
    opens_handed = link.opens();
  }

  int number(int k) const { return options.axes[static_cast<std::size_t>(k)]; }
  std::string name(int k) const {
    return fmt::format("{} ({})", axis_name(static_cast<Axis>(k)), number(k));
  }

  // ":Main:Sub? 1;Sub? 2;Sub? 3" over the present axes (B.2: siblings need no prefix).
  std::string each_axis(const std::string& main, const std::string& sub,
                        const std::string& tail = "") const {
    std::string m;
    for (int k : present)
      m += m.empty() ? fmt::format(":{}:{} {}{}", main, sub, number(k), tail)
                     : fmt::format(";{} {}{}", sub, number(k), tail);
    return m;
  }
  // ":Status:CSR? A1DYN;CSR? A2DYN": the profiler-complete bits (B.10).
  std::string profiler_bits() const {
    std::string m;
    for (int k : present)
      m += fmt::format("{}CSR? A{}DYN", m.empty() ? ":Status:" : ";", number(k));
    return m;
  }
  // ":Mode? 1;:Mode? 2": a query of a root node, one axis each.
  std::string each_root(const std::string& main) const {
    std::string m;
    for (int k : present) m += fmt::format("{}:{}? {}", m.empty() ? "" : ";", main, number(k));
    return m;
  }

  void check_present(Axis axis, const char* what) const {
    if (number(static_cast<int>(axis)) <= 0)
      throw LimitError(fmt::format("{} axis {}: this table has no such axis (station axes)", what,
                                   axis_name(axis)));
  }
  void check_factory(Axis axis, const char* what, double rate_dps, double accel_dps2) const {
    if (!factory) return;
    const AxisLimits& f = factory->axes[static_cast<std::size_t>(axis)];
    if (std::abs(rate_dps) > f.max_rate_dps)
      throw LimitError(
          fmt::format("{} axis {}: rate {} deg/s exceeds the controller's factory limit {} deg/s "
                      "(:Limit:Absolute? {}; nothing sent)",
                      what, axis_name(axis), std::abs(rate_dps), f.max_rate_dps,
                      number(static_cast<int>(axis))));
    if (accel_dps2 > f.max_accel_dps2)
      throw LimitError(fmt::format(
          "{} axis {}: acceleration {} deg/s^2 exceeds the controller's factory limit {} deg/s^2 "
          "(:Limit:Absolute? {}; nothing sent)",
          what, axis_name(axis), accel_dps2, f.max_accel_dps2, number(static_cast<int>(axis))));
  }

  std::string profile_limits(int k, char mode, double rate_dps, double accel_dps2) const {
    const int n = number(k);
    switch (options.profile_limits) {
      case AclOptions::ProfileLimits::kLegacy:
        return mode == 'P' ? fmt::format(":Limit:Rate P,{},{:.5f};Acceleration P,{},{:.5f};", n,
                                         rate_dps, n, accel_dps2)
                           : fmt::format(":Limit:Acceleration R,{},{:.5f};", n, accel_dps2);
      case AclOptions::ProfileLimits::kAxisFirst: {
        const AxisLimits f =
            factory ? factory->axes[static_cast<std::size_t>(k)] : AxisLimits{rate_dps, accel_dps2};
        return fmt::format(":Limit {},{},{:.5f},{:.5f},{:.5f};", n, mode,
                           mode == 'P' ? rate_dps : f.max_rate_dps, accel_dps2,
                           jerk[static_cast<std::size_t>(k)]);
      }
      case AclOptions::ProfileLimits::kNone:
        return "";
    }
    return "";
  }

  // The demand in the axis's own range: (-180, 180], or [0, 360) when the factory position limits
  // say the axis lives there.
  double demand_position(int k, double position_deg) const {
    const double p = wrap_180(position_deg);
    const auto& r = position_range[static_cast<std::size_t>(k)];
    if (r.first < r.second && (p < r.first || p > r.second) && p + 360 <= r.second) return p + 360;
    return p;
  }

  void read_factory_limits() {
    StationLimits f = options.limits;
    for (int k : present) {
      const std::vector<std::string> v =
          split_results(request(fmt::format(":Limit:Absolute? {}", number(k))), ',');
      const std::string what = fmt::format(":Limit:Absolute? {}", number(k));
      if (v.size() < 2)
        throw Error(fmt::format("{} ({}): expected rate,acc,jerk[,lo,hi,vtrip], got '{}'", what,
                                description, fmt::join(v, ",")));
      auto& a = f.axes[static_cast<std::size_t>(k)];
      a.max_rate_dps = parse_acl_number(v[0], what);
      a.max_accel_dps2 = parse_acl_number(v[1], what);
      if (v.size() >= 3) jerk[static_cast<std::size_t>(k)] = parse_acl_number(v[2], what);
      if (v.size() >= 5)
        position_range[static_cast<std::size_t>(k)] = {parse_acl_number(v[3], what),
                                                       parse_acl_number(v[4], what)};
      spdlog::info("turntable: axis {} factory limits {} deg/s, {} deg/s^2", name(k),
                   a.max_rate_dps, a.max_accel_dps2);
    }
    factory = f;
  }

  std::string error_queue() {
    try {
      return request(":Status:MSG? QERROR,ALL");
    } catch (const Error& e) {
      return std::string("(error queue unreadable: ") + e.what() + ")";
    }
  }

  TurntableStatus read_status() {
    const std::size_t n = present.size();
    const std::string message = "*STB?;" + each_axis("Read", "Position?") + ";" +
                                each_axis("Read", "Rate?") + ";" + profiler_bits() + ";" +
                                each_root("Mode") + ";" + each_root("Interlock") +
                                ";:Utility:Lockout?";
    const std::vector<std::string> r = split_results(request(message));
    if (r.size() != 2 + 5 * n)
      throw Error(fmt::format("{}: status read answered {} results, expected {}: '{}'", description,
                              r.size(), 2 + 5 * n, fmt::join(r, ";")));
    TurntableStatus s;
    const int stb = static_cast<int>(parse_acl_number(r[0], "*STB?"));
    std::vector<std::string> axis_faults;
    for (std::size_t i = 0; i < n; ++i) {
      const int k = present[i];
      AxisStatus& a = s.axes[static_cast<std::size_t>(k)];
      a.position_deg = wrap_360(parse_acl_number(r[1 + i], ":Read:Position? " + name(k)));
      a.rate_dps = parse_acl_number(r[1 + n + i], ":Read:Rate? " + name(k));
      const int dyn = static_cast<int>(
          parse_acl_number(r[1 + 2 * n + i], "A" + std::to_string(number(k)) + "DYN"));
      const AclMode mode = parse_acl_mode(r[1 + 3 * n + i], ":Mode? " + name(k));
      const AclInterlock il = parse_acl_interlock(r[1 + 4 * n + i], ":Interlock? " + name(k));
      modes[static_cast<std::size_t>(k)] = mode;
      a.in_position = (mode == AclMode::kPosition && (dyn & kDynPositionDone)) ||
                      (mode == AclMode::kRate && (dyn & kDynRateDone));
      a.moving = std::abs(a.rate_dps) > kRestRateDps;
      a.fault = il == AclInterlock::kFault;
      if (a.fault) axis_faults.push_back("axis " + name(k) + " interlock Fault");
      if (enabled && !a.fault && mode != expected[static_cast<std::size_t>(k)] &&
          latched_fault.empty() && lockout_on(r.back()))
        latched_fault =
            fmt::format("axis {} reads mode {}, hilt set {}: another host is driving the table",
                        name(k), to_string(mode), to_string(expected[static_cast<std::size_t>(k)]));
    }
    const bool lockout = lockout_on(r.back());
    if ((stb & (kStbInterlock | kStbErrorQueue)) || !axis_faults.empty()) {
      std::string text = fmt::format("{}", fmt::join(axis_faults, ", "));
      const std::string queue = error_queue();
      if (!queue.empty()) text += (text.empty() ? "" : ": ") + queue;
      if (text.empty()) text = fmt::format("*STB? {}", stb);
      if (latched_fault.empty() || latched_fault.find(text) == std::string::npos)
        latched_fault = latched_fault.empty() ? text : latched_fault + "; " + text;
    }
    s.fault = !latched_fault.empty();
    s.fault_name = latched_fault;
    s.remote_enabled = lockout;
    s.remote_lost = enabled && !lockout;
    s.ready = !s.fault;
    s.all_in_position = true;
    for (int k : present) {
      const AxisStatus& a = s.axes[static_cast<std::size_t>(k)];
      s.all_in_position = s.all_in_position && a.in_position;
      s.any_moving = s.any_moving || a.moving;
    }
    return s;
  }

  void require_enabled(const std::string& what) const {
    if (!enabled) throw Error(what + ": remote control is not enabled (enable first)");
  }

  // Off, at rest, interlocks open, lockout off; true when every step was answered.
  bool safe_stop() noexcept {
    bool ok = true;
    auto step = [&](const std::string& what, auto f) {
      try {
        f();
      } catch (const std::exception& e) {
        ok = false;
        try {
          spdlog::error("turntable: safe stop: {}: {}", what, e.what());
        } catch (...) {
        }
      }
    };
    step("Mode:Off", [&] {
      command(each_axis("Mode", "Off"));
      for (int k : present) expected[static_cast<std::size_t>(k)] = AclMode::kOff;
    });
    step("wait for rest", [&] {
      const double until = now_s() + kStopWaitS;
      while (now_s() < until) {
        bool rest = true;
        for (const std::string& v : split_results(request(each_axis("Read", "Rate?"))))
          rest = rest && std::abs(parse_acl_number(v, ":Read:Rate?")) < kStopRestRateDps;
        if (rest) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    });
    step("Interlock:Open", [&] { command(each_axis("Interlock", "Open")); });
    step("Utility:Lockout OFF", [&] { command(":Utility:Lockout OFF"); });
    return ok;
  }

  AclOptions options;
  AclLink link;
  std::string description;
  std::vector<int> present;  // hilt axes (0..2) the table has
  std::recursive_mutex mutex;
  std::unique_ptr<AclKeeper> keeper;
  int opens_handed = 0;
  std::atomic<bool> enabled{false};
  bool touched = false;  // hilt took the lockout: disable() must give the table back
  std::string idn;
  std::optional<StationLimits> factory;
  std::array<double, kAxisCount> jerk{10000, 10000, 10000};
  std::array<std::pair<double, double>, kAxisCount> position_range{};
  std::array<AclMode, kAxisCount> expected{AclMode::kOff, AclMode::kOff, AclMode::kOff};
  std::array<AclMode, kAxisCount> modes{AclMode::kOff, AclMode::kOff, AclMode::kOff};
  std::string latched_fault;
};

AclTurntable::AclTurntable(AclOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

AclTurntable::~AclTurntable() {
  if (impl_->enabled || impl_->touched) {
    spdlog::warn("turntable: still enabled at shutdown: safe stop ({})", impl_->description);
    disable();
  }
}

void AclTurntable::connect() {
  std::lock_guard lock(impl_->mutex);
  impl_->link.open();
  impl_->idn = impl_->request("*IDN?");
  spdlog::info("turntable: connected ({}), *IDN? {}", impl_->description, impl_->idn);
  impl_->read_factory_limits();
}

Identity AclTurntable::identify() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->idn.empty()) impl_->idn = impl_->request("*IDN?");
  Identity id;
  id.axis_count = static_cast<int>(impl_->present.size());
  id.description = fmt::format("{}, *IDN? {}", impl_->description, impl_->idn);
  return id;
}

void AclTurntable::enable() {
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  // Another host holds the table when it has the lockout and an axis servoed (docs/turntable.md
  // "Another host driving the same table": what this cannot see).
  const bool lockout = lockout_on(m.request(":Utility:Lockout?"));
  const std::vector<std::string> il = split_results(m.request(m.each_root("Interlock")));
  std::vector<std::string> servoed, faulted;
  for (std::size_t i = 0; i < m.present.size() && i < il.size(); ++i) {
    const AclInterlock state = parse_acl_interlock(il[i], ":Interlock? " + m.name(m.present[i]));
    if (state == AclInterlock::kClosed) servoed.push_back(m.name(m.present[i]));
    if (state == AclInterlock::kFault) faulted.push_back(m.name(m.present[i]));
  }
  if (lockout && !servoed.empty())
    throw FaultError(fmt::format(
        "enable refused: another host appears to drive the table ({}): the lockout is already ON "
        "and axis {} servoed (:Interlock? answers Close); hilt sent nothing",
        m.description, fmt::join(servoed, ", ")));
  if (!faulted.empty()) {
    const std::string queue = m.error_queue();
    if (!m.options.reset_faulted_on_enable)
      throw FaultError(fmt::format(
          "enable refused: axis {} interlock Fault{}{} ({}); clear it once its cause is gone "
          "(hilt turntable clear-fault)",
          fmt::join(faulted, ", "), queue.empty() ? "" : ": ", queue, m.description));
    m.command(m.options.reset_with_axis ? m.each_axis("Interlock", "Reset") : ":Interlock:Reset");
  }
  m.touched = true;
  try {
    m.command(":Utility:Lockout ON");
    m.command(":Status:MSGCLR QERROR");
    m.latched_fault.clear();
    if (m.options.keeper && !m.keeper) {
      m.keeper = std::make_unique<AclKeeper>(m.options, m.link.fd());
      m.opens_handed = m.link.opens();
      spdlog::info("turntable: keeper pid {} will safe the table if hilt dies", m.keeper->pid());
    }
    m.command(m.each_axis("Mode", "Off"));
    m.expected.fill(AclMode::kOff);
    m.command(m.each_axis("Interlock", "Close"));
  } catch (...) {
    m.safe_stop();
    m.keeper.reset();
    m.touched = false;
    throw;
  }
  m.enabled = true;
  spdlog::info("turntable: lockout ON, every axis servoed in Off ({})", m.description);
}

void AclTurntable::disable() noexcept {
  try {
    std::lock_guard lock(impl_->mutex);
    Impl& m = *impl_;
    if (!m.enabled && !m.touched) return;
    const bool ok = m.safe_stop();
    m.enabled = false;
    m.touched = false;
    if (m.keeper) {
      if (ok) {
        m.keeper->stand_down();
      } else {
        spdlog::error("turntable: safe stop incomplete: the keeper (pid {}) tries again",
                      m.keeper->pid());
      }
      m.keeper.reset();  // without a stand-down: the keeper safes the table on its own link
    }
    if (ok)
      spdlog::info("turntable: every axis Off, interlocks open, lockout off ({})", m.description);
  } catch (const std::exception& e) {
    spdlog::error("turntable: disable: {}", e.what());
  }
}

void AclTurntable::move_to(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) {
  check_move(impl_->options.limits, axis, position_deg, max_rate_dps, accel_dps2);
  impl_->check_present(axis, "move");
  impl_->check_factory(axis, "move", max_rate_dps, accel_dps2);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  m.require_enabled(std::string("move axis ") + axis_name(axis));
  const int k = static_cast<int>(axis);
  m.command(fmt::format("{}:Mode:Position {};:Demand:Position {},{:.5f}",
                        m.profile_limits(k, 'P', max_rate_dps, accel_dps2), m.number(k),
                        m.number(k), m.demand_position(k, position_deg)));
  m.expected[static_cast<std::size_t>(k)] = AclMode::kPosition;
}

void AclTurntable::move_axes(const std::array<double, kAxisCount>& positions_deg,
                             const std::array<double, kAxisCount>& max_rate_dps,
                             const std::array<double, kAxisCount>& accel_dps2) {
  Impl& m = *impl_;
  for (int k = 0; k < kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    check_move(m.options.limits, static_cast<Axis>(k), positions_deg[i], max_rate_dps[i],
               accel_dps2[i]);
    if (m.number(k) <= 0 && std::abs(wrap_180(positions_deg[i])) > 1e-9)
      m.check_present(static_cast<Axis>(k), "move");
    if (m.number(k) > 0)
      m.check_factory(static_cast<Axis>(k), "move", max_rate_dps[i], accel_dps2[i]);
  }
  std::lock_guard lock(m.mutex);
  m.require_enabled("move axes");
  // One message: the axes start in the same servo frame (B.2).
  std::string limits, modes, demands;
  for (int k : m.present) {
    const auto i = static_cast<std::size_t>(k);
    limits += m.profile_limits(k, 'P', max_rate_dps[i], accel_dps2[i]);
    modes += fmt::format("{}Position {}", modes.empty() ? ":Mode:" : ";", m.number(k));
    demands += fmt::format("{}Position {},{:.5f}", demands.empty() ? ";:Demand:" : ";", m.number(k),
                           m.demand_position(k, positions_deg[i]));
  }
  m.command(limits + modes + demands);
  for (int k : m.present) m.expected[static_cast<std::size_t>(k)] = AclMode::kPosition;
}

void AclTurntable::set_rate(Axis axis, double rate_dps, double accel_dps2) {
  check_rate(impl_->options.limits, axis, rate_dps, accel_dps2);
  impl_->check_present(axis, "rate");
  impl_->check_factory(axis, "rate", rate_dps, accel_dps2);
  std::lock_guard lock(impl_->mutex);
  Impl& m = *impl_;
  m.require_enabled(std::string("rate axis ") + axis_name(axis));
  const int k = static_cast<int>(axis);
  m.command(fmt::format("{}:Mode:Rate {};:Demand:Rate {},{:.5f}",
                        m.profile_limits(k, 'R', rate_dps, accel_dps2), m.number(k), m.number(k),
                        rate_dps));
  m.expected[static_cast<std::size_t>(k)] = AclMode::kRate;
}

void AclTurntable::stop_all() noexcept {
  try {
    std::lock_guard lock(impl_->mutex);
    if (!impl_->enabled && !impl_->touched) return;  // never a table hilt did not take
    impl_->command(impl_->each_axis("Mode", "Off"));
    impl_->expected.fill(AclMode::kOff);
  } catch (const std::exception& e) {
    spdlog::error("turntable: stop all (every axis Off) failed: {}", e.what());
  }
}

void AclTurntable::clear_fault() {
  {
    std::lock_guard lock(impl_->mutex);
    Impl& m = *impl_;
    m.command(m.options.reset_with_axis ? m.each_axis("Interlock", "Reset") : ":Interlock:Reset");
    m.command(":Status:MSGCLR QERROR");
    m.latched_fault.clear();
    if (m.enabled) {
      m.command(m.each_axis("Mode", "Off"));
      m.expected.fill(AclMode::kOff);
      m.command(m.each_axis("Interlock", "Close"));
    }
  }
  const TurntableStatus s = status();
  if (s.fault)
    throw FaultError("clear fault: " + fault_description(s) +
                     " persists: its cause is still present");
  spdlog::info("turntable: interlock reset, error queue cleared ({})", impl_->description);
}

TurntableStatus AclTurntable::status() {
  std::lock_guard lock(impl_->mutex);
  return impl_->read_status();
}

InPositionRule AclTurntable::done_rule(const InPositionRule& requested) const {
  InPositionRule rule = requested;
  rule.tolerance_deg = impl_->options.window_deg;
  rule.dwell_s = impl_->options.dwell_s;
  rule.controller_done = true;  // the profiler's bit AND the window over the dwell
  return rule;
}

std::optional<StationLimits> AclTurntable::controller_limits() {
  std::lock_guard lock(impl_->mutex);
  return impl_->factory;
}

void AclTurntable::safe_stop_now() noexcept {
  try {
    std::lock_guard lock(impl_->mutex);
    impl_->touched = true;
  } catch (...) {
  }
  disable();
}

const AclOptions& AclTurntable::options() const noexcept { return impl_->options; }
bool AclTurntable::enabled() const noexcept { return impl_->enabled; }
std::string AclTurntable::idn() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->idn;
}

}  // namespace hilt::turntable
