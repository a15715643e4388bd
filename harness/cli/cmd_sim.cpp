// hilt sim: the simulated rig as separate hardware (the unit on a pty or a TCP port, the turntable
// on a Modbus TCP port, paced to the wall clock times --time-scale), or a capture at full speed
// (--capture FILE). The parts are sim/'s and turntable/sim/'s; this file maps options onto them:
// sim::SimOptions (the rig, shared with `hilt run --sim-...`), sim::CaptureProgram,
// sim::UnitStreamOptions with sim::PacingOptions, turntable_sim::TurntableServerOptions.
#include <pty.h>
#include <spdlog/spdlog.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/controller_drill_options.hpp"
#include "harness/cli/unit_drill_options.hpp"
#include "sim/capture_program.hpp"
#include "sim/paced_world.hpp"
#include "sim/raw_pty.hpp"
#include "sim/shared_world.hpp"
#include "sim/sim_options.hpp"
#include "sim/unit_modbus_server.hpp"
#include "sim/unit_stream_drills.hpp"
#include "sim/unit_stream_server.hpp"
#include "turntable/sim/acl_server.hpp"
#include "turntable/sim/turntable_server.hpp"

namespace hilt::cli {
namespace {

constexpr double kMaxTimeScale = 10000.0;
constexpr double kMaxModbusResponseDelayS = 60.0;

struct ServeOptions {
  // The units on the table (a batch fixture's, docs/batch.md): A, B, ... each with its own links.
  int units = 1;
  bool rins_pty = false;
  // TCP ports of the units' serial streams: one per unit, or one for all (0: any free port; P: P,
  // P+1, ...); none: ptys.
  std::vector<int> rins_tcp_ports;
  std::vector<std::string> pty_links;  // one per unit, "" or "-" for none
  sim::PacingOptions pacing;
  // The turntable's Modbus TCP server (turntable/sim/turntable_server.hpp).
  std::optional<int> modbus_port;
  bool modbus_rtu = false;  // the table over Modbus RTU on a pty instead
  std::string modbus_bind = "127.0.0.1";
  std::string modbus_word_order = "ABCD";
  double modbus_response_delay_s = 0.0;
  turntable_sim::ControllerDrills controller = default_sim_controller();
  // The turntable as an ACUTROL3000 controller in ACL instead (turntable/sim/acl_server.hpp).
  std::string tt_protocol = "modbus";
  std::optional<int> acl_port;  // TCP (9878 when --tt-protocol acl names no link)
  bool acl_pty = false;         // on a pseudo-terminal (the RS-232 link)
  std::string acl_pty_link;
  std::string acl_framing = "prefixed";
  bool acl_mode_words = false;
  bool acl_pm180 = false;
  int acl_fault_axis = 3;
  std::vector<std::string> acl_factory_rate;  // AXIS:DPS
  // The unit's RINS-MB-1 Modbus server (sim/unit_modbus_server.hpp), beside its serial stream.
  // Ports of the units' Modbus servers: one per unit ("-": none), or one for all as --rins-tcp.
  std::vector<std::string> unit_modbus_ports;
  bool unit_modbus_rtu = false;
  std::string unit_modbus_pty_link;
  sim::UnitModbusOptions unit_modbus;
  std::vector<double> unit_modbus_delay;  // S[,FRACTION]
  // The unit's serial-stream drills (sim/unit_stream_drills.hpp); the restart drives both servers.
  sim::UnitStreamDrills unit_stream;
  std::string drill_unit;  // the unit (A, B, ...) the --unit-... drills act on; empty: every unit
};

// Per-unit values of the rig's options, as given: one value (every unit) or one per unit.
struct RigLists {
  std::vector<double> encoder_delay_s, accel_delay_s;
  std::vector<std::uint64_t> seeds;
};

struct CliOptions {
  sim::SimOptions rig;
  RigLists rig_lists;
  std::string capture_path;
  sim::CaptureProgram program;
  std::vector<double> compensate;  // ENCODER_S,ACCEL_S
  ServeOptions serve;
};

// ---- capture at full speed ---------------------------------------------------------------------

int run_capture_mode(const CliOptions& o, const sim::WorldConfig& config) {
  sim::CaptureProgram program = o.program;
  if (!o.compensate.empty()) {
    if (o.compensate.size() != 2)
      throw InputError("--compensate: give ENCODER_S,ACCEL_S (two values)");
    program.compensation_s = std::array<double, 2>{o.compensate[0], o.compensate[1]};
  }
  program.validate();
  auto world = std::make_unique<sim::World>(config);
  sim::FileSink file(o.capture_path);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::CaptureSummary summary =
      sim::run_capture(*world, program, file, [](double t, double total) {
        spdlog::debug("capture: {:.0f} of {:.0f} s of rig time", t, total);
      });
  file.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("capture: {} ({} bytes, {} cycles, {:.1f} s of rig time in {:.2f} s)",
               o.capture_path, file.bytes(), summary.cycles, summary.duration_s, wall);
  for (const sim::SchemeRun& s : summary.schemes) {
    std::cout << "scheme inner_rate_dps=" << s.inner_rate_dps << " t_start_s=" << s.t_start_s
              << " t_end_s=" << s.t_end_s << '\n';
  }
  return terminal::kExitOk;
}

// ---- the unit and the turntable as separate hardware -------------------------------------------

void check_serve_options(const ServeOptions& o) {
  const double scale = o.pacing.time_scale;
  if (!(scale > 0.0) || !std::isfinite(scale) || scale > kMaxTimeScale)
    throw InputError("--time-scale: must be within (0, 10000], got " + std::to_string(scale));
  if (o.pacing.duration_s && !(*o.pacing.duration_s > 0.0))
    throw InputError("--duration: must be positive");
}

// Unit k's value of a list given once for all (0 stays 0: any free port; P: P + k) or per unit.
int port_of(const std::vector<int>& ports, std::size_t k) {
  if (ports.size() == 1) return ports[0] == 0 ? 0 : ports[0] + static_cast<int>(k);
  return ports.at(k);
}

std::string unit_name(std::size_t k) { return std::string(1, static_cast<char>('A' + k)); }

std::unique_ptr<sim::UnitStreamServer> open_unit_stream(const ServeOptions& o, std::size_t k) {
  sim::UnitStreamOptions so;
  if (!o.rins_tcp_ports.empty()) {
    so.transport = sim::UnitStreamOptions::Transport::kTcp;
    so.tcp_port = port_of(o.rins_tcp_ports, k);
  }
  if (k < o.pty_links.size() && o.pty_links[k] != "-") so.pty_symlink = o.pty_links[k];
  so.time_scale = o.pacing.time_scale;
  return std::make_unique<sim::UnitStreamServer>(so);
}

// Whether unit k takes the --unit-... drills.
bool drilled(const ServeOptions& o, std::size_t k) {
  return o.drill_unit.empty() || o.drill_unit == unit_name(k);
}

// Unit k's Modbus server port (none: it serves only its stream).
std::optional<int> unit_modbus_port(const ServeOptions& o, std::size_t k) {
  if (o.unit_modbus_rtu) return 0;
  if (o.unit_modbus_ports.empty()) return std::nullopt;
  const std::string& given =
      o.unit_modbus_ports.size() == 1 ? o.unit_modbus_ports[0] : o.unit_modbus_ports.at(k);
  if (given == "-") return std::nullopt;
  int port = 0;
  try {
    port = std::stoi(given);
  } catch (const std::exception&) {
    throw InputError("--unit-modbus-port " + given + ": a port (0: any free one) or '-' for none");
  }
  if (port < 0 || port > 65535)
    throw InputError("--unit-modbus-port " + given + ": must be within 0..65535");
  return o.unit_modbus_ports.size() == 1 && port != 0 ? port + static_cast<int>(k) : port;
}

// The turntable's Modbus server and, over RTU, the pty it serves (the server stops before the
// pty closes).
struct ServedTable {
  std::unique_ptr<turntable_sim::TurntableServer> server;
  int pty_master = -1, pty_slave = -1;
  std::string line;  // what stdout prints: modbus:ADDR:PORT or modbus-rtu:DEVICE
  ServedTable() = default;
  ServedTable(const ServedTable&) = delete;
  ServedTable& operator=(const ServedTable&) = delete;
  ~ServedTable() {
    if (server) server->stop();
    server.reset();
    if (pty_master >= 0) ::close(pty_master);
    if (pty_slave >= 0) ::close(pty_slave);  // kept open meanwhile: no hang-up between clients
  }
};

// The turntable's Modbus server, in its own thread, commanding the world's turntable at w.now():
// over TCP, or over RTU on a pty (libmodbus serves the master; clients open the slave path).
std::unique_ptr<ServedTable> start_modbus(const ServeOptions& o, sim::SharedWorld& shared) {
  auto table = std::make_unique<ServedTable>();
  turntable_sim::TurntableServerOptions so;
  so.address = o.modbus_bind;
  so.port = o.modbus_port.value_or(0);
  so.word_order =
      o.modbus_word_order == "CDAB" ? turntable::WordOrder::kCDAB : turntable::WordOrder::kABCD;
  so.drills = o.controller;
  auto server = std::make_unique<turntable_sim::TurntableServer>(
      [&shared](const turntable_sim::ModelFunction& f) { shared.with_table(f); }, so);
  server->set_response_delay(o.modbus_response_delay_s);
  if (o.modbus_rtu) {
    char name[256] = {};
    if (::openpty(&table->pty_master, &table->pty_slave, name, nullptr, nullptr) < 0)
      throw Error("--modbus-rtu: openpty failed");
    termios tio{};
    if (::tcgetattr(table->pty_slave, &tio) == 0) {
      ::cfmakeraw(&tio);
      ::tcsetattr(table->pty_slave, TCSANOW, &tio);
    }
    server->start_rtu(table->pty_master);
    table->line = std::string("modbus-rtu:") + name;
  } else {
    server->start_tcp();
    table->line = "modbus:" + o.modbus_bind + ":" + std::to_string(server->port());
  }
  table->server = std::move(server);
  return table;
}

// The turntable as an ACL controller, over TCP or on a pty (the server stops before the pty
// closes).
struct ServedAclTable {
  std::unique_ptr<turntable_sim::AclServer> server;
  sim::RawPty pty;
  std::string line;  // what stdout prints: acl:ADDR:PORT or acl-serial:DEVICE
  ~ServedAclTable() {
    if (server) server->stop();
    if (pty.master >= 0) ::close(pty.master);
    if (pty.slave >= 0) ::close(pty.slave);
  }
};

constexpr int kAclDefaultPort = 9878;  // TM-9384C section 1

std::unique_ptr<ServedAclTable> start_acl(const ServeOptions& o, sim::SharedWorld& shared) {
  auto table = std::make_unique<ServedAclTable>();
  turntable_sim::AclServerOptions so;
  so.address = o.modbus_bind;
  so.port = o.acl_port.value_or(kAclDefaultPort);
  so.framing =
      o.acl_framing == "line" ? turntable::AclFraming::kLine : turntable::AclFraming::kPrefixed;
  so.mode_words = o.acl_mode_words;
  so.range_pm180 = o.acl_pm180;
  so.fault_axis = o.acl_fault_axis;
  so.drills = o.controller;
  for (const std::string& item : o.acl_factory_rate) {
    const std::size_t colon = item.find(':');
    int axis = 0;
    double dps = 0;
    try {
      axis = std::stoi(item.substr(0, colon));
      dps = std::stod(item.substr(colon + 1));
    } catch (const std::exception&) {
      axis = 0;
    }
    if (colon == std::string::npos || axis < 1 || axis > 3 || !(dps > 0))
      throw InputError("--acl-factory-rate " + item + ": expected AXIS:DPS, axis 1..3, DPS > 0");
    so.factory_rate_dps[static_cast<std::size_t>(axis - 1)] = dps;
  }
  table->server = std::make_unique<turntable_sim::AclServer>(
      [&shared](const turntable_sim::ModelFunction& f) { shared.with_table(f); }, so);
  if (o.acl_pty) {
    table->pty = sim::open_raw_pty("--acl-pty");
    if (!o.acl_pty_link.empty()) sim::point_symlink(o.acl_pty_link, table->pty.name);
    table->server->start_serial(table->pty.master);
    table->line = "acl-serial:" + (o.acl_pty_link.empty() ? table->pty.name : o.acl_pty_link);
  } else {
    table->server->start_tcp();
    table->line = "acl:" + o.modbus_bind + ":" + std::to_string(table->server->port());
  }
  return table;
}

sim::UnitModbusOptions unit_modbus_options(const ServeOptions& o, const sim::WorldConfig& config,
                                           std::size_t k) {
  sim::UnitModbusOptions m = o.unit_modbus;
  if (!drilled(o, k)) {  // the drills act on another unit: this one's Modbus line is clean
    const sim::UnitModbusOptions clean;
    m.drop_replies = clean.drop_replies;
    m.fail_at_s = clean.fail_at_s;
    m.silent_at_s = clean.silent_at_s;
  }
  if (o.unit_modbus_rtu) {
    m.transport = sim::UnitModbusOptions::Transport::kPty;
    if (o.units == 1) m.pty_symlink = o.unit_modbus_pty_link;
  } else {
    m.tcp_port = unit_modbus_port(o, k).value_or(0);
  }
  if (!o.unit_modbus_delay.empty() && drilled(o, k)) {
    m.reply_delay_s = o.unit_modbus_delay[0];
    if (o.unit_modbus_delay.size() > 1) m.delay_fraction = o.unit_modbus_delay[1];
  }
  if (drilled(o, k)) {
    m.restart_at_s = o.unit_stream.restart_at_s;
    m.boot_s = o.unit_stream.boot_s;
  }
  m.imu_available = config.imu_frames;
  m.counter_start = config.counter_start;
  m.seed = config.seed;
  m.validate();
  return m;
}

// One unit's links in `hilt sim`: its serial stream, its Modbus server and the stream's drills.
struct ServedUnit {
  std::unique_ptr<sim::UnitStreamServer> stream;
  std::unique_ptr<sim::WorldInput> to_world;
  std::unique_ptr<sim::UnitModbusServer> modbus;
  std::unique_ptr<sim::UnitStreamDrillFilter> drills;
};

int run_server_mode(const ServeOptions& o, const std::vector<sim::WorldConfig>& configs) {
  check_serve_options(o);
  sim::SharedWorld shared(configs);
  std::vector<ServedUnit> units(configs.size());
  std::vector<sim::PacedUnit> paced;
  for (std::size_t k = 0; k < units.size(); ++k) {
    ServedUnit& u = units[k];
    u.stream = open_unit_stream(o, k);
    // The device path (or tcp:HOST:PORT) on stdout, as socat prints it; logs go to stderr.
    std::cout << u.stream->description() << std::endl;
    spdlog::info("sim: unit {} on {}, time scale {}", unit_name(k), u.stream->description(),
                 o.pacing.time_scale);
    u.to_world = std::make_unique<sim::WorldInput>(shared, k);
    if (unit_modbus_port(o, k)) {
      u.modbus = std::make_unique<sim::UnitModbusServer>(unit_modbus_options(o, configs[k], k),
                                                         *u.to_world);
      std::cout << u.modbus->link_spec() << std::endl;  // what `hilt capture --link` takes
    }
    if (o.unit_stream.any() && drilled(o, k))
      u.drills = std::make_unique<sim::UnitStreamDrillFilter>(
          o.unit_stream, static_cast<std::uint32_t>(configs[k].counter_start), configs[k].seed);
    paced.push_back({u.stream.get(), u.modbus.get(), u.drills.get()});
  }
  std::unique_ptr<ServedTable> modbus;
  if (o.modbus_port || o.modbus_rtu) {
    modbus = start_modbus(o, shared);
    std::cout << modbus->line << std::endl;
  }
  std::unique_ptr<ServedAclTable> acl;
  if (o.tt_protocol == "acl") {
    acl = start_acl(o, shared);
    std::cout << acl->line << std::endl;
  }
  const ScopedStopSignals signals;
  const double t_end = sim::run_paced(shared, paced, o.pacing, signals.received());
  std::size_t dropped = 0;
  for (const ServedUnit& u : units) dropped += u.stream->dropped_bytes();
  spdlog::info("sim: stopped{} at {:.3f} s of rig time; {} bytes dropped on the links",
               signals.requested() ? " by signal" : "", t_end, dropped);
  return terminal::kExitOk;
}

// The units' rigs: one value of an option for all, or one per unit; seeds S, S+1, ... unless given
// per unit.
std::vector<sim::WorldConfig> unit_configs(const CliOptions& o) {
  const auto n = static_cast<std::size_t>(o.serve.units);
  const auto check = [&](std::size_t given, const char* flag) {
    if (given > 1 && given != n)
      throw InputError(std::string(flag) + ": " + std::to_string(given) + " values for " +
                       std::to_string(n) + " units (--units): give one or one per unit");
  };
  const RigLists& l = o.rig_lists;
  check(l.encoder_delay_s.size(), "--encoder-delay");
  check(l.accel_delay_s.size(), "--accel-delay");
  check(l.seeds.size(), "--seed");
  check(o.serve.rins_tcp_ports.size(), "--rins-tcp");
  check(o.serve.pty_links.size(), "--pty-link");
  check(o.serve.unit_modbus_ports.size(), "--unit-modbus-port");
  const auto pick = [](const auto& list, std::size_t k) {
    return list.size() == 1 ? list[0] : list[k];
  };
  std::vector<sim::WorldConfig> configs;
  for (std::size_t k = 0; k < n; ++k) {
    sim::SimOptions r = o.rig;
    if (!l.encoder_delay_s.empty()) r.encoder_delay_s = pick(l.encoder_delay_s, k);
    if (!l.accel_delay_s.empty()) r.accel_delay_s = pick(l.accel_delay_s, k);
    if (!l.seeds.empty()) r.seed = pick(l.seeds, k);
    if (l.seeds.size() <= 1) r.seed += k;
    configs.push_back(sim::world_config(r));
  }
  return configs;
}

int run(const CliOptions& o) {
  const ServeOptions& s = o.serve;
  for (int port : s.rins_tcp_ports)
    if (port < 0 || port > 65535) throw InputError("--rins-tcp: port must be within 0..65535");
  if (s.units < 1 || s.units > 16) throw InputError("--units: 1 to 16 units");
  if (!s.drill_unit.empty() &&
      (s.drill_unit.size() != 1 || s.drill_unit[0] < 'A' || s.drill_unit[0] >= 'A' + s.units))
    throw InputError("--drill-unit " + s.drill_unit + ": one of the units A.." +
                     unit_name(static_cast<std::size_t>(s.units - 1)));
  if (s.units > 1 && s.unit_modbus_rtu && !s.unit_modbus_pty_link.empty())
    throw InputError("--unit-modbus-pty-link names one pty: not with --units");
  if (s.modbus_port && (*s.modbus_port < 0 || *s.modbus_port > 65535))
    throw InputError("--modbus-port: port must be within 0..65535");
  if (!(s.modbus_response_delay_s >= 0 && s.modbus_response_delay_s <= kMaxModbusResponseDelayS))
    throw InputError("--modbus-response-delay: must be within [0, 60] s");
  check_controller_drills(s.controller);
  if (s.tt_protocol != "acl" && (s.acl_port || s.acl_pty))
    throw InputError("--acl-port/--acl-pty serve the table in ACL: add --tt-protocol acl");
  if (s.tt_protocol == "acl" && (s.modbus_port || s.modbus_rtu))
    throw InputError("--tt-protocol acl serves the table in ACL: drop --modbus-port/--modbus-rtu");
  if (s.acl_port && (*s.acl_port < 0 || *s.acl_port > 65535))
    throw InputError("--acl-port: port must be within 0..65535");
  s.unit_stream.validate();
  if (o.capture_path.empty()) return run_server_mode(s, unit_configs(o));
  if (s.units > 1) throw InputError("--capture writes one unit's capture: drop --units");
  const sim::WorldConfig config = unit_configs(o).front();
  if (s.rins_pty || !s.rins_tcp_ports.empty())
    throw InputError("--capture runs with no link: drop --rins-pty/--rins-tcp");
  if (s.modbus_port || s.modbus_rtu)
    throw InputError("--capture runs with no link: drop --modbus-port/--modbus-rtu");
  if (!s.unit_modbus_ports.empty() || s.unit_modbus_rtu)
    throw InputError("--capture runs with no link: drop --unit-modbus-port/--unit-modbus-rtu");
  if (s.unit_stream.any())
    throw InputError("--capture runs with no link: the --unit-... drills need one");
  return run_capture_mode(o, config);
}

// ---- options -----------------------------------------------------------------------------------

// A comma-separated list of numbers, `min`..`max` of them.
CLI::Option* add_list(CLI::App& sub, const std::string& name, std::vector<double>& values,
                      const std::string& help, int min, int max) {
  return sub.add_option(name, values, help)->delimiter(',')->expected(min, max);
}

void add_rig_options(CLI::App& sub, sim::SimOptions& r, RigLists& lists) {
  sub.add_option("--encoder-delay", lists.encoder_delay_s,
                 "gyro-encoder asynchrony dt_ge, s (encoder leads when positive; |S| <= 0.01; "
                 "default 3.5e-4); with --units, one per unit (comma list)")
      ->delimiter(',');
  sub.add_option("--accel-delay", lists.accel_delay_s,
                 "gyro-accelerometer asynchrony dt_ga, s (accelerometer lags when positive; "
                 "default 5.2e-4); with --units, one per unit")
      ->delimiter(',');
  sub.add_flag("--ideal", r.ideal,
               "every sensor error off (only the delays and quantisation remain); error options "
               "given as well still apply");
  sub.add_option("--hysteresis", r.hysteresis_deg,
                 "inner encoder hysteresis, deg: forward minus backward reading error");
  sub.add_option("--outer-hysteresis", r.outer_hysteresis_deg, "outer encoder hysteresis, deg");
  add_list(sub, "--encoder-harmonic", r.encoder_harmonic,
           "inner encoder first-harmonic error AMP_DEG[,PHASE_DEG]", 1, 2);
  add_list(sub, "--outer-encoder-harmonic", r.outer_encoder_harmonic,
           "outer encoder first-harmonic error AMP_DEG[,PHASE_DEG]", 1, 2);
  add_list(sub, "--gyro-bias", r.gyro_bias_dph, "gyro bias deg/h: one value or x,y,z (0.005)", 1,
           3);
  sub.add_option("--gyro-arw", r.gyro_arw_dpsh, "angle random walk deg/sqrt(h) (0.0005)");
  add_list(sub, "--gyro-scale", r.gyro_scale_ppm, "gyro scale-factor error ppm: one or x,y,z", 1,
           3);
  add_list(sub, "--accel-bias", r.accel_bias_ug, "accelerometer bias ug: one or x,y,z (20)", 1, 3);
  sub.add_option("--accel-vrw", r.accel_vrw_ug_rhz, "velocity random walk ug/sqrt(Hz) (5)");
  add_list(sub, "--accel-scale", r.accel_scale_ppm, "accelerometer scale-factor error ppm", 1, 3);
  sub.add_flag("--fixed-bias-signs", r.fixed_bias_signs,
               "use the bias values as given (default: each axis' sign drawn from the seed)");
  add_list(sub, "--initial-attitude-error", r.initial_attitude_error_arcsec,
           "navigation start error E,N,U arcsec (rotation vector of the computed frame)", 3, 3);
  sub.add_option("--seed", lists.seeds,
                 "random seed (same seed, same bytes); with --units, one per unit (default: "
                 "S, S+1, ...)")
      ->delimiter(',');
  sub.add_option("--lat", r.site.lat_deg, "site latitude deg (40)");
  sub.add_option("--lon", r.site.lon_deg, "site longitude deg (116)");
  sub.add_option("--height", r.site.height_m, "site height m (50)");
  sub.add_option("--table-zero-azimuth", r.site.table_zero_azimuth_deg,
                 "azimuth of the turntable's zero, deg (0: the unit starts at East-North-Up)");
  sub.add_flag("--imu-frames", r.imu_frames, "also send the optional IMU frame each cycle");
  sub.add_option("--counter-start", r.counter_start, "cycle counter of the first frame");
  sub.add_option("--bit-error-rate", r.bit_error_rate, "link bit error rate (0)");
  sub.add_option("--drop-rate", r.frame_drop_rate, "fraction of frames not sent (0)");
}

void add_capture_options(CLI::App& sub, CliOptions& o) {
  sim::CaptureProgram& p = o.program;
  sub.add_option("--capture", o.capture_path,
                 "write a capture FILE at full speed with no link, then exit");
  add_list(sub, "--rates", p.inner_rates_dps,
           "capture: inner rates deg/s, comma-separated (1,6,12)", 1, 64);
  sub.add_option("--cycles", p.cycles, "capture: inner cycles per step (4)");
  sub.add_option("--outer-rate", p.outer_rate_dps, "capture: outer rate deg/s (30)");
  sub.add_option("--outer-angle", p.outer_angle_deg, "capture: outer angle deg (180)");
  sub.add_option("--rest-before", p.rest_before_s, "capture: rest before the first scheme, s (10)");
  sub.add_option("--gap", p.gap_s, "capture: rest between schemes, s (5)");
  sub.add_option("--rest-after", p.rest_after_s, "capture: rest after the last scheme, s (10)");
  add_list(sub, "--compensate", o.compensate,
           "capture: send SET_COMPENSATION ENCODER_S,ACCEL_S before the first scheme", 2, 2);
}

// The unit's serial stream and the pacing of the world.
void add_unit_stream_options(CLI::App& sub, ServeOptions& s) {
  auto* pty = sub.add_flag("--rins-pty", s.rins_pty, "the unit on a pseudo-terminal (default)");
  auto* tcp = sub.add_option("--rins-tcp", s.rins_tcp_ports,
                             "the unit on TCP PORT at 127.0.0.1 (0: any free port; printed); "
                             "with --units, one port per unit or P for P, P+1, ...")
                  ->delimiter(',');
  pty->excludes(tcp);
  sub.add_option("--pty-link", s.pty_links,
                 "also make PATH a symlink to the pty device (with --units: one per unit)")
      ->delimiter(',');
  sub.add_option("--units", s.units,
                 "this many units on the table, A, B, ... (a batch fixture; docs/batch.md): each "
                 "its own stream (and Modbus server), one table for all");
  sub.add_option("--drill-unit", s.drill_unit,
                 "with --units: the unit (A, B, ...) the --unit-... drills act on (default all)");
  sub.add_option("--time-scale", s.pacing.time_scale, "rig seconds per wall second (1)");
  sub.add_option("--duration", s.pacing.duration_s, "stop after S seconds of rig time");
}

// The turntable over TT-MB-1 (Modbus TCP or RTU) with its drills.
void add_table_modbus_options(CLI::App& sub, ServeOptions& s) {
  sub.add_option("--modbus-port", s.modbus_port,
                 "serve the turntable over Modbus TCP (TT-MB-1) on PORT (0: any free port; printed "
                 "as modbus:ADDR:PORT)");
  sub.add_flag("--modbus-rtu", s.modbus_rtu,
               "serve the turntable over Modbus RTU (TT-MB-1, unit 1) on a pseudo-terminal "
               "instead (printed as modbus-rtu:DEVICE; any baud and parity on the client side)")
      ->excludes("--modbus-port");
  sub.add_option("--modbus-bind", s.modbus_bind, "address of the Modbus server (127.0.0.1)");
  sub.add_option("--modbus-word-order", s.modbus_word_order,
                 "32-bit word order of the Modbus server: ABCD (default) or CDAB")
      ->check(CLI::IsMember({"ABCD", "CDAB"}));
  sub.add_option("--modbus-response-delay", s.modbus_response_delay_s,
                 "answer every Modbus request this late, s (fault drill)");
  add_controller_drill_options(sub, s.controller);
}

// The turntable over ACL (ACUTROL3000), with the readings of part B it can take.
void add_table_acl_options(CLI::App& sub, ServeOptions& s) {
  sub.add_option("--tt-protocol", s.tt_protocol,
                 "the turntable's protocol: modbus (TT-MB-1, --modbus-port/--modbus-rtu) or acl "
                 "(ACUTROL3000 ACL, --acl-port/--acl-pty; TCP 9878 by default)")
      ->check(CLI::IsMember({"modbus", "acl"}));
  auto* acl_tcp = sub.add_option("--acl-port", s.acl_port,
                                 "serve ACL on TCP PORT at 127.0.0.1 (0: any free port; printed "
                                 "as acl:ADDR:PORT)");
  auto* acl_pty = sub.add_flag("--acl-pty", s.acl_pty,
                               "serve ACL on a pseudo-terminal (the RS-232 link; printed as "
                               "acl-serial:DEVICE)");
  acl_tcp->excludes(acl_pty);
  sub.add_option("--acl-pty-link", s.acl_pty_link, "also make PATH a symlink to the ACL pty");
  sub.add_option("--acl-framing", s.acl_framing,
                 "ACL replies: prefixed (8-byte header, default) or line (text and LF)")
      ->check(CLI::IsMember({"prefixed", "line"}));
  sub.add_flag("--acl-mode-words", s.acl_mode_words,
               ":Mode? answers a word (Position) instead of a letter (P)");
  sub.add_flag("--acl-pm180", s.acl_pm180, "positions read in (-180, 180] instead of [0, 360)");
  sub.add_option("--acl-fault-axis", s.acl_fault_axis,
                 "the axis (1..3) that --tt-fault-at trips with a hardware interlock fault (3)")
      ->check(CLI::Range(1, 3));
  sub.add_option("--acl-factory-rate", s.acl_factory_rate,
                 "the factory rate limit :Limit:Absolute? reports for an axis, AXIS:DPS "
                 "(repeatable; default the table's)");
}

// The unit over RINS-MB-1 (Modbus TCP or RTU) and the unit's drills.
void add_unit_modbus_options(CLI::App& sub, ServeOptions& s) {
  sim::UnitModbusOptions& m = s.unit_modbus;
  auto* mb_tcp = sub.add_option("--unit-modbus-port", s.unit_modbus_ports,
                                "the unit also serves RINS-MB-1 over Modbus TCP on 127.0.0.1:PORT "
                                "(0: any free port; its link spec is printed); with --units, one "
                                "per unit ('-': none) or P for P, P+1, ...")
                     ->delimiter(',');
  auto* mb_rtu = sub.add_flag("--unit-modbus-rtu", s.unit_modbus_rtu,
                              "the unit also serves RINS-MB-1 over Modbus RTU on a pty (its link "
                              "spec is printed)");
  mb_tcp->excludes(mb_rtu);
  sub.add_option("--unit-modbus-pty-link", s.unit_modbus_pty_link,
                 "also make PATH a symlink to the unit's Modbus RTU pty");
  sub.add_option("--unit-modbus-unit-id", m.unit_id, "Modbus unit id of the unit (1)")
      ->check(CLI::Range(1, 247));
  sub.add_option("--unit-modbus-fifo", m.fifo_depth, "the unit's FIFO depth, records (4000)");
  sub.add_option("--unit-modbus-drop-replies", m.drop_replies,
                 "leave this fraction of Modbus requests unanswered (executed, reply lost; drill)");
  add_list(sub, "--unit-modbus-reply-delay", s.unit_modbus_delay,
           "answer Modbus requests S seconds late (wall time), optionally only a FRACTION of them: "
           "S[,FRACTION] (drill)",
           1, 2);
  add_unit_drill_options(sub, s.unit_stream);
  sub.add_option("--unit-modbus-fail-at", m.fail_at_s,
                 "the unit fails S s of rig time after its first record: every Modbus request "
                 "answers exception 4 (server device failure) from then on (drill)");
  sub.add_option("--unit-modbus-silent-at", m.silent_at_s,
                 "the unit's Modbus port falls silent S s of rig time after its first record: no "
                 "request answered from then on (drill)");
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<CliOptions>();
  add_rig_options(sub, o->rig, o->rig_lists);
  add_capture_options(sub, *o);
  add_unit_stream_options(sub, o->serve);
  add_table_modbus_options(sub, o->serve);
  add_table_acl_options(sub, o->serve);
  add_unit_modbus_options(sub, o->serve);
  return [o] { return run(*o); };
}

const RegisterCommand kRegister{
    {"sim", "the simulated rig: the unit on a pty or TCP port, or a capture at full speed", setup}};

}  // namespace
}  // namespace hilt::cli
