// hilt turntable --station FILE status | enable | enu | move AXIS DEG | rate AXIS DPS | stop |
// clear-fault: service work on the station's table. A live status line on a terminal (plain lines
// otherwise) goes to stderr; `status` prints to stdout (--json for scripts).
//
// Exit paths: every command that enables stops all axes and disables remote control when it ends,
// on an error, an exception or Ctrl-C/SIGTERM (SafeStopGuard + StopSignals). `enu` and `move` end
// at rest at the target with remote control disabled; with --hold they keep holding it under
// remote control (heartbeat running) until Ctrl-C or --duration. `enable` and `rate` run until
// Ctrl-C or --duration. `stop` stops and disables; `status` changes nothing.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/clock.hpp"
#include "core/error.hpp"
#include "harness/cli/command.hpp"
#include "harness/station/station.hpp"
#include "turntable/attitude.hpp"
#include "turntable/limits.hpp"
#include "turntable/modbus_turntable.hpp"
#include "turntable/register_map.hpp"
#include "turntable/safe_stop.hpp"
#include "turntable/sim/sim_turntable.hpp"

namespace hilt::harness {
namespace {

using turntable::Axis;
using turntable::TurntableStatus;

constexpr double kPollS = 0.1;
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

std::string status_line(const TurntableStatus& s, const turntable::RegisterMap& map) {
  std::string line;
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const auto& a = s.axes[static_cast<std::size_t>(k)];
    line += fmt::format("{} {:9.4f}° {:+8.3f}°/s {} | ", turntable::axis_name(static_cast<Axis>(k)),
                        a.position_deg, a.rate_dps,
                        a.fault         ? "FLT"
                        : a.in_position ? "POS"
                        : a.moving      ? "MOV"
                                        : "---");
  }
  line += s.remote_enabled ? "enabled" : "disabled";
  if (!s.ready) line += " NOT-READY";
  if (s.emergency_stop) line += " E-STOP";
  if (s.fault)
    line += fmt::format(" FAULT {} ({})", s.fault_code, turntable::fault_name(map, s.fault_code));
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
  explicit StatusPrinter(const turntable::RegisterMap& map)
      : map_(map), tty_(isatty(STDERR_FILENO) != 0) {}
  ~StatusPrinter() {
    if (tty_ && printed_) std::fputs("\n", stderr);
  }
  void show(const TurntableStatus& s, double now_s) {
    const std::string line = status_line(s, map_);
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
  const turntable::RegisterMap& map_;
  bool tty_;
  bool printed_ = false;
  double last_s_ = -1e9;
};

struct Rig {
  Station station;
  turntable::RegisterMap map = turntable::tt_mb_1_map();
  SteadyClock clock;
  std::unique_ptr<turntable::Turntable> table;
  bool thread_safe_stop = false;  // the Modbus backend may be stopped from the signal thread
};

Rig open_rig(const Options& o) {
  Rig rig;
  rig.station = o.station_file.empty() ? default_sim_station() : load_station(o.station_file);
  if (rig.station.turntable.kind == TurntableKind::kSimulated) {
    rig.table = std::make_unique<turntable::SimTurntable>(rig.clock, rig.station.limits,
                                                          rig.station.site.table_zero_azimuth_deg);
  } else {
    const turntable::ModbusOptions mo = modbus_options(rig.station);
    rig.map = mo.map;
    rig.table = std::make_unique<turntable::ModbusTurntable>(mo);
    rig.thread_safe_stop = true;
  }
  rig.table->connect();
  const turntable::Identity id = rig.table->identify();
  spdlog::info("station {}: {} ({} axes, firmware {:#06x})", rig.station.id, id.description,
               id.axis_count, id.firmware_version);
  return rig;
}

// Shows the live status until `done` (or the duration, or a signal); returns false on a signal.
template <class Done>
bool watch(Rig& rig, turntable::StopSignals& signals, double duration_s, Done done,
           bool fail_on_fault = true) {
  StatusPrinter printer(rig.map);
  const double start = rig.clock.now_s();
  while (true) {
    const TurntableStatus s = rig.table->status();
    const double now = rig.clock.now_s();
    printer.show(s, now);
    if (signals.requested()) return false;
    if (fail_on_fault && s.emergency_stop) throw Error("emergency stop active");
    if (fail_on_fault && s.fault)
      throw Error(fmt::format("controller fault {} ({})", s.fault_code,
                              turntable::fault_name(rig.map, s.fault_code)));
    if (done(s)) return true;
    if (duration_s > 0 && now - start >= duration_s) return true;
    rig.clock.sleep_for(kPollS);
  }
}

int run(const std::string& command, const Options& o) {
  if (command == "move" || command == "rate") parse_axis(o.axis);  // bad input before any I/O
  Rig rig = open_rig(o);
  turntable::Turntable& table = *rig.table;
  turntable::StopSignals signals([&rig](int) {
    if (rig.thread_safe_stop) rig.table->stop_all();
  });

  if (command == "status") {
    if (o.watch) {
      watch(
          rig, signals, o.duration_s, [](const TurntableStatus&) { return false; }, false);
      return kExitOk;
    }
    const TurntableStatus s = table.status();
    if (o.json)
      std::cout << status_json(s).dump(2) << '\n';
    else
      std::cout << status_line(s, rig.map) << '\n';
    return kExitOk;
  }
  if (command == "stop") {
    table.stop_all();
    table.disable();
    std::cout << status_line(table.status(), rig.map) << '\n';
    return kExitOk;
  }
  if (command == "clear-fault") {
    table.clear_fault();
    std::cout << status_line(table.status(), rig.map) << '\n';
    return kExitOk;
  }

  // Station limits before a single register is written (enable included).
  const turntable::StationLimits& limits = rig.station.limits;
  if (command == "move")
    turntable::check_move(limits, parse_axis(o.axis), o.value, o.rate_dps, o.accel_dps2);
  if (command == "enu")
    for (int k = 0; k < turntable::kAxisCount; ++k)
      turntable::check_move(limits, static_cast<Axis>(k), 0, o.rate_dps, o.accel_dps2);
  if (command == "rate") turntable::check_rate(limits, parse_axis(o.axis), o.value, o.accel_dps2);

  turntable::SafeStopGuard guard(table, "hilt turntable " + command);
  auto never = [](const TurntableStatus&) { return false; };
  // A signal ends enable/rate/--hold normally (exit 0), after the safe stop says why.
  auto ended_by = [&](bool finished) {
    if (!finished) guard.stop_now(turntable::signal_name(signals.signal_number()));
  };
  if (command == "enable") {
    table.enable();
    ended_by(watch(rig, signals, o.duration_s, never));
    return kExitOk;
  }
  if (command == "rate") {
    const Axis axis = parse_axis(o.axis);
    table.enable();
    table.set_rate(axis, o.value, o.accel_dps2);
    ended_by(watch(rig, signals, o.duration_s, never));
    return kExitOk;
  }
  if (command == "enu" || command == "move") {
    const TurntableStatus before = table.status();
    std::array<double, 3> targets{};
    turntable::MoveProfile profile;
    profile.max_rate_dps = {o.rate_dps, o.rate_dps, o.rate_dps};
    profile.accel_dps2 = {o.accel_dps2, o.accel_dps2, o.accel_dps2};
    table.enable();
    if (command == "enu") {
      targets = turntable::axes_for_attitude({}, rig.station.site.table_zero_azimuth_deg);
      turntable::set_enu(table, rig.station.site.table_zero_azimuth_deg, profile);
    } else {
      const Axis axis = parse_axis(o.axis);
      for (int k = 0; k < 3; ++k)
        targets[static_cast<std::size_t>(k)] =
            before.axes[static_cast<std::size_t>(k)].position_deg;
      targets[static_cast<std::size_t>(axis)] = turntable::wrap_360(o.value);
      table.move_to(axis, o.value, o.rate_dps, o.accel_dps2);
    }
    double longest = 0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(
          longest,
          std::abs(turntable::wrap_180(targets[static_cast<std::size_t>(k)] -
                                       before.axes[static_cast<std::size_t>(k)].position_deg)));
    const double timeout_s = o.timeout_s > 0
                                 ? o.timeout_s
                                 : 10.0 + 2.0 * (longest / o.rate_dps + o.rate_dps / o.accel_dps2);
    const double start = rig.clock.now_s();
    bool arrived = false;
    const bool finished = watch(rig, signals, 0, [&](const TurntableStatus& s) {
      arrived = s.all_in_position;
      return arrived || rig.clock.now_s() - start > timeout_s;
    });
    if (signals.requested()) guard.stop_now(turntable::signal_name(signals.signal_number()));
    signals.throw_if_requested();
    if (finished && !arrived)
      throw Error(fmt::format("{}: not in position after {:.0f} s", command, timeout_s));
    spdlog::info("in position: {}", status_line(table.status(), rig.map));
    if (o.hold) {
      spdlog::info("holding under remote control until Ctrl-C{}",
                   o.duration_s > 0 ? fmt::format(" or {} s", o.duration_s) : "");
      ended_by(watch(rig, signals, o.duration_s, never));
    }
    return kExitOk;
  }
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

const RegisterCommand kRegister{
    {"turntable", "service work on the station's turntable (status, enable, enu, move, rate, stop)",
     setup}};

}  // namespace
}  // namespace hilt::harness
