// hilt turntable --station FILE status | enable | enu | move AXIS DEG | rate AXIS DPS | stop |
// clear-fault: service work on the station's table. A live status line on a terminal (plain lines
// otherwise) goes to stderr; `status` prints to stdout (--json for scripts).
//
// Exit paths: every command that enables stops all axes and disables remote control when it ends,
// on an error, an exception or Ctrl-C/SIGTERM (SafeStopGuard + ScopedStopSignals, polled every
// 0.1 s). `enu` and `move` end at rest at the target (turntable::wait_in_position, the one rule)
// with remote control disabled; with --hold they keep holding it under remote control (heartbeat
// running) until Ctrl-C or --duration. `enable` and `rate` run until Ctrl-C or --duration. `stop`
// stops and disables; `status` changes nothing (and takes no station lock; every other command
// does).
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/angles.hpp"
#include "core/clock.hpp"
#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "harness/cli/command.hpp"
#include "harness/run/station_turntable.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"
#include "turntable/acl_keeper.hpp"
#include "turntable/acl_turntable.hpp"
#include "turntable/attitude.hpp"
#include "turntable/faults.hpp"
#include "turntable/in_position.hpp"
#include "turntable/limits.hpp"
#include "turntable/register_map.hpp"
#include "turntable/safe_stop.hpp"

namespace hilt::cli {
namespace {

using turntable::Axis;
using turntable::AxisTargets;
using turntable::TurntableStatus;

constexpr double kPollS = 0.1;  // status reads; also bounds the reaction to Ctrl-C
constexpr double kPlainLineEveryS = 1.0;

struct Options {
  std::string station_file;
  bool json = false;
  bool watch = false;
  bool hold = false;
  double duration_s = 0;  // 0: until Ctrl-C
  double timeout_s = 0;   // 0: from the move's length
  std::string axis;
  double value = 0;
  double rate_dps = 10;
  double accel_dps2 = 10;
};

Axis parse_axis(const std::string& name) {
  if (name == "outer" || name == "0") return Axis::kOuter;
  if (name == "middle" || name == "1") return Axis::kMiddle;
  if (name == "inner" || name == "2") return Axis::kInner;
  throw InputError("unknown axis '" + name + "' (expected outer, middle, inner or 0, 1, 2)");
}

const char* axis_state(const turntable::AxisStatus& a) {
  if (a.fault) return "FLT";
  if (a.in_position) return "POS";
  return a.moving ? "MOV" : "---";
}

std::string status_line(const TurntableStatus& s) {
  std::string line;
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const auto& a = s.axes[static_cast<std::size_t>(k)];
    line += fmt::format("{} {:9.4f}° {:+8.3f}°/s {} | ", turntable::axis_name(static_cast<Axis>(k)),
                        a.position_deg, a.rate_dps, axis_state(a));
  }
  line += s.remote_enabled ? "enabled" : "disabled";
  if (!s.ready) line += " NOT-READY";
  if (const std::string fault = turntable::fault_description(s); !fault.empty())
    line += ", " + fault;
  return line;
}

nlohmann::json status_json(const TurntableStatus& s) {
  nlohmann::json axes = nlohmann::json::array();
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const auto& a = s.axes[static_cast<std::size_t>(k)];
    axes.push_back({{"axis", turntable::axis_name(static_cast<Axis>(k))},
                    {"position_deg", a.position_deg},
                    {"rate_dps", a.rate_dps},
                    {"in_position", a.in_position},
                    {"moving", a.moving},
                    {"limit", a.limit},
                    {"fault", a.fault}});
  }
  return {{"ready", s.ready},
          {"all_in_position", s.all_in_position},
          {"any_moving", s.any_moving},
          {"fault", s.fault},
          {"fault_code", s.fault_code},
          {"emergency_stop", s.emergency_stop},
          {"remote_enabled", s.remote_enabled},
          {"axes", axes}};
}

// The live status line: rewritten in place on a terminal, a plain line a second otherwise.
class StatusPrinter {
 public:
  StatusPrinter() : tty_(isatty(STDERR_FILENO) != 0) {}
  ~StatusPrinter() {
    if (tty_ && printed_) std::fputs("\n", stderr);
  }
  void show(const TurntableStatus& s, double now_s) {
    const std::string line = status_line(s);
    if (tty_) {
      std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
      printed_ = true;
    } else if (now_s - last_s_ >= kPlainLineEveryS) {
      std::fprintf(stderr, "%s\n", line.c_str());
      last_s_ = now_s;
    }
    std::fflush(stderr);
  }

 private:
  bool tty_;
  bool printed_ = false;
  double last_s_ = -1e9;
};

std::unique_ptr<turntable::Turntable> connected(std::unique_ptr<turntable::Turntable> table,
                                                const station::Station& station) {
  table->connect();
  const turntable::Identity id = table->identify();
  spdlog::info("station {}: {} ({} axes, firmware {:#06x})", station.id, id.description,
               id.axis_count, id.firmware_version);
  return table;
}

// The station's table for one command, connected; Ctrl-C and SIGTERM are recorded from then on
// (while connecting they still end the process at once: nothing is enabled yet).
// Every command but `status` takes the station lock on the table's endpoint before connecting
// (docs/turntable.md, "One station, one master"): a table a run holds is refused at once.
struct Session {
  Session(const Options& o, bool exclusive)
      : station(o.station_file.empty() ? station::default_sim_station()
                                       : station::load_station(o.station_file)),
        lock(station::StationLock::take(exclusive ? station::turntable_resources(station)
                                                  : std::vector<station::LockedResource>{})),
        table(connected(run::make_turntable(station, clock), station)) {}

  station::Station station;
  station::StationLock lock;
  SteadyClock clock;
  std::unique_ptr<turntable::Turntable> table;
  ScopedStopSignals signals;
};

// Shows the live status for `duration_s` (0: until a signal); false when a signal ended it. A
// fault or an emergency stop throws unless `during` is empty.
bool watch(Session& s, double duration_s, const std::string& during) {
  StatusPrinter printer;
  const double start = s.clock.now_s();
  while (true) {
    const TurntableStatus status = s.table->status();
    const double now = s.clock.now_s();
    printer.show(status, now);
    if (s.signals.requested()) return false;
    if (!during.empty()) turntable::check_no_fault(status, during);
    if (duration_s > 0 && now - start >= duration_s) return true;
    s.clock.sleep_for(kPollS);
  }
}

// Keeps the table as it is under remote control until --duration or a signal; a signal ends it
// normally (exit 0), after the safe stop has said why.
int hold(Session& s, turntable::SafeStopGuard& guard, const std::string& command,
         double duration_s) {
  if (!watch(s, duration_s, command)) guard.stop_now(signal_name(s.signals.signal()));
  return terminal::kExitOk;
}

int print_status(Session& s, const Options& o) {
  if (o.watch) {
    watch(s, o.duration_s, "");
    return terminal::kExitOk;
  }
  const TurntableStatus status = s.table->status();
  std::cout << (o.json ? status_json(status).dump(2) : status_line(status)) << '\n';
  return terminal::kExitOk;
}

int stop_and_disable(Session& s) {
  // An ACL table that another process left moving: this process never enabled it, so its own
  // stop and disable would change nothing; the service command safes it anyway.
  if (auto* acl = dynamic_cast<turntable::AclTurntable*>(s.table.get())) acl->safe_stop_now();
  s.table->stop_all();
  s.table->disable();
  std::cout << status_line(s.table->status()) << '\n';
  return terminal::kExitOk;
}

int clear_fault(Session& s) {
  s.table->clear_fault();
  std::cout << status_line(s.table->status()) << '\n';
  return terminal::kExitOk;
}

// The station's limits before a single register is written (enable included).
void check_limits_first(const std::string& command, const Options& o,
                        const turntable::StationLimits& limits) {
  if (command == "move")
    turntable::check_move(limits, parse_axis(o.axis), o.value, o.rate_dps, o.accel_dps2);
  if (command == "enu")
    for (int k = 0; k < turntable::kAxisCount; ++k)
      turntable::check_move(limits, static_cast<Axis>(k), 0, o.rate_dps, o.accel_dps2);
  if (command == "rate") turntable::check_rate(limits, parse_axis(o.axis), o.value, o.accel_dps2);
}

int enable_and_hold(Session& s, const Options& o) {
  turntable::SafeStopGuard guard(*s.table, "hilt turntable enable");
  s.table->enable();
  return hold(s, guard, "enable", o.duration_s);
}

int run_at_rate(Session& s, const Options& o) {
  turntable::SafeStopGuard guard(*s.table, "hilt turntable rate");
  s.table->enable();
  s.table->set_rate(parse_axis(o.axis), o.value, o.accel_dps2);
  return hold(s, guard, "rate", o.duration_s);
}

// Commands the move (enabled already); returns its targets, the axes it does not move at rest.
AxisTargets command_move(Session& s, const std::string& command, const Options& o) {
  if (command == "enu") {
    turntable::MoveProfile profile;
    profile.max_rate_dps = {o.rate_dps, o.rate_dps, o.rate_dps};
    profile.accel_dps2 = {o.accel_dps2, o.accel_dps2, o.accel_dps2};
    return turntable::set_enu(*s.table, s.station.site.table_zero_azimuth_deg, profile);
  }
  const Axis axis = parse_axis(o.axis);
  s.table->move_to(axis, o.value, o.rate_dps, o.accel_dps2);
  AxisTargets targets{turntable::kAnyPosition, turntable::kAnyPosition, turntable::kAnyPosition};
  targets[static_cast<std::size_t>(axis)] = wrap_360(o.value);
  return targets;
}

// --timeout, else twice the longest axis' travel time plus its ramps, plus 10 s.
double move_timeout_s(const Options& o, const TurntableStatus& before, const AxisTargets& targets) {
  if (o.timeout_s > 0) return o.timeout_s;
  double longest_deg = 0;
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (std::isnan(targets[i])) continue;
    longest_deg =
        std::max(longest_deg, std::abs(wrap_180(targets[i] - before.axes[i].position_deg)));
  }
  return 10.0 + 2.0 * (longest_deg / o.rate_dps + o.rate_dps / o.accel_dps2);
}

// Waits for the move with the live status line; a signal safe-stops and throws Interrupted.
void wait_arrival(Session& s, turntable::SafeStopGuard& guard, const std::string& command,
                  const AxisTargets& targets, double timeout_s) {
  StatusPrinter printer;
  turntable::InPositionWait wait;
  wait.poll_s = kPollS;
  wait.on_status = [&](const TurntableStatus& status) {
    printer.show(status, s.clock.now_s());
    if (!s.signals.requested()) return;
    guard.stop_now(signal_name(s.signals.signal()));
    s.signals.throw_if_requested();
  };
  if (!turntable::wait_in_position(*s.table, s.clock, targets, timeout_s, wait))
    throw Error(fmt::format("{}: not in position after {:.0f} s", command, timeout_s));
}

int move_and_wait(Session& s, const std::string& command, const Options& o) {
  turntable::SafeStopGuard guard(*s.table, "hilt turntable " + command);
  const TurntableStatus before = s.table->status();
  s.table->enable();
  const AxisTargets targets = command_move(s, command, o);
  wait_arrival(s, guard, command, targets, move_timeout_s(o, before, targets));
  spdlog::info("in position: {}", status_line(s.table->status()));
  if (!o.hold) return terminal::kExitOk;
  spdlog::info("holding under remote control until Ctrl-C{}",
               o.duration_s > 0 ? fmt::format(" or {} s", o.duration_s) : "");
  return hold(s, guard, command, o.duration_s);
}

int run(const std::string& command, const Options& o) {
  if (command == "move" || command == "rate") parse_axis(o.axis);  // bad input before any I/O
  Session s(o, command != "status");
  if (command == "status") return print_status(s, o);
  if (command == "stop") return stop_and_disable(s);
  if (command == "clear-fault") return clear_fault(s);
  check_limits_first(command, o, s.station.limits);
  if (command == "enable") return enable_and_hold(s, o);
  if (command == "rate") return run_at_rate(s, o);
  if (command == "enu" || command == "move") return move_and_wait(s, command, o);
  throw InputError("unknown turntable command " + command);
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<Options>();
  auto cmd = std::make_shared<std::string>();
  sub.add_option("--station", o->station_file,
                 "station file (YAML); default: the built-in simulated table")
      ->check(CLI::ExistingFile);
  sub.require_subcommand(1);
  auto add = [&](const char* name, const char* help) {
    CLI::App* c = sub.add_subcommand(name, help);
    c->callback([cmd, name] { *cmd = name; });
    return c;
  };
  CLI::App* status = add("status", "read and print the status (changes nothing)");
  status->add_flag("--json", o->json, "JSON on stdout");
  status->add_flag("--watch", o->watch, "live status until Ctrl-C (or --duration)");
  status->add_option("--duration", o->duration_s, "seconds to watch");
  CLI::App* enable = add("enable", "enable remote control (heartbeat) until Ctrl-C, then disable");
  enable->add_option("--duration", o->duration_s, "seconds, then disable");
  CLI::App* enu = add("enu", "move to East-North-Up (using the station's table-zero azimuth)");
  CLI::App* move = add("move", "move one axis to a position");
  move->add_option("axis", o->axis, "outer | middle | inner")->required();
  move->add_option("deg", o->value, "target position, deg")->required();
  for (CLI::App* c : {enu, move}) {
    c->add_option("--rate", o->rate_dps, "maximum rate, deg/s (default 10)");
    c->add_option("--accel", o->accel_dps2, "acceleration, deg/s^2 (default 10)");
    c->add_option("--timeout", o->timeout_s,
                  "seconds to reach the target (default: from the move)");
    c->add_flag("--hold", o->hold,
                "keep holding under remote control until Ctrl-C (or --duration)");
    c->add_option("--duration", o->duration_s, "seconds to hold with --hold");
  }
  CLI::App* rate = add("rate", "rate mode on one axis until Ctrl-C (or --duration), then stop");
  rate->add_option("axis", o->axis, "outer | middle | inner")->required();
  rate->add_option("dps", o->value, "rate, deg/s")->required();
  rate->add_option("--accel", o->accel_dps2, "acceleration, deg/s^2 (default 10)");
  rate->add_option("--duration", o->duration_s, "seconds, then stop and disable");
  add("stop", "stop all axes and disable remote control");
  add("clear-fault", "clear a latched fault (e.g. the watchdog's)");
  return [o, cmd] { return run(*cmd, *o); };
}

// `hilt keeper`: the ACL table's keeper, started by the driver (turntable/acl_keeper.hpp); not
// for operators, so not in the help.
Action keeper_setup(CLI::App& sub) {
  sub.group("");
  auto options = std::make_shared<std::string>();
  auto parent = std::make_shared<int>(0);
  sub.add_option("--options", *options, "the driver's options")->required();
  sub.add_option("--parent", *parent, "the harness's pid (for the record)");
  return [options] {
    constexpr int kChannelFd = 3;  // where AclKeeper put its end of the socket
    return turntable::run_acl_keeper(turntable::parse_keeper_arguments(*options), kChannelFd);
  };
}

const RegisterCommand kKeeper{{"keeper", "the ACL table's keeper (started by hilt)", keeper_setup}};

const RegisterCommand kRegister{
    {"turntable", "service work on the station's turntable (status, enable, enu, move, rate, stop)",
     setup}};

}  // namespace
}  // namespace hilt::cli
