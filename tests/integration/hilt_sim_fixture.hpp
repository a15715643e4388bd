#pragma once
// Test fixture: `hilt sim` as separate hardware (the table over real Modbus TCP on loopback, the
// unit on a real pseudo-terminal, or behind the stable path of a symlink to it as
// /dev/serial/by-id/ gives, or on a loopback TCP port as a serial device server), a station file
// that reaches it, and the database of the runs. Subclasses add hilt sim options (fault drills).
#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "db/results_store.hpp"
#include "harness/station/station.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/foreign_master_watch.hpp"
#include "tests/support/temp_dir.hpp"
#include "turntable/modbus_turntable.hpp"

namespace hilt {

using testing::ChildProcess;
using testing::eventually;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

inline const std::string kHilt = HILT_EXE;
// Rig seconds per wall second in hilt sim. The unit's stream over a pty or loopback TCP keeps up
// (ci-drill at 500 lost nothing, at 1000 a fifth of its frames), the table's controller answers
// in wall time at any scale, and a run's waits are in rig time with timeouts in clock time.
constexpr double kTimeScale = 300;
// The wall-time drills on the controller's replies (late, lost, busy) were sized to bite often
// enough at 200 (drill_matrix_test.cpp, acl_drill_matrix_test.cpp): the cells that count their
// bites run there.
constexpr double kReplyDrillTimeScale = 200;
// Rig seconds after hilt sim started, for the drills scheduled in the first scheme of ci-drill or
// ci-acceptance. At kTimeScale that scheme begins about 1.2 s of wall time after hilt sim starts
// on an idle machine (the foreign-master watch and the attitude check: 370 rig s), later on a
// loaded one (1.6 s: 480 rig s), and lasts 430 rig s: 600 is 120 to 230 rig s into it, with up
// to 0.4 s of wall time to spare before and 0.65 s after.
constexpr double kMidScheme = 600;
// The same for a run whose station watches for another host only kQuickWatchMs: its scheme
// begins 0.6 s of wall time earlier (180 rig s idle, 270 with 0.3 s lost to load): 420 is 240 to
// 150 rig s into it.
constexpr double kMidSchemeQuickWatch = 420;
// A unit over Modbus is polled, two records a poll: at 100 its 20,000 records/s are within what
// the poller reads (ci-acceptance over Modbus at 100x lost nothing, hilt_modbus_unit_test.cpp;
// docs/rins-link.md), with the FIFO's 20 s as 0.2 s of wall time to spare.
constexpr double kModbusUnitTimeScale = 100;
constexpr int kWatchdogFault = 7;  // TT-MB-1 fault code
// Nobody else drives hilt sim's table: the runs whose point is a drill elsewhere watch for another
// host kQuickWatchMs (tests/support/foreign_master_watch.hpp), not 600 ms (a fifth of a drill
// cell); the full runs and the cells that count reply drills keep 600.
using testing::kQuickWatchMs;
// ci-acceptance up to its estimate, for runs whose point is what happens in the first scheme.
inline const std::string kCiDrill =
    std::string(HILT_SOURCE_DIR) + "/tests/integration/ci-drill.yaml";

// A free loopback TCP port (bound and released; good enough for a test).
inline int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

inline bool port_open(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  ::close(fd);
  return ok;
}

// The run's steps recorded so far (nullopt while the database or the run is not there yet), read
// as an engineer would during a run: without creating the file or recovering anything.
inline std::optional<std::size_t> steps_recorded(const std::filesystem::path& db) {
  if (!std::filesystem::exists(db)) return std::nullopt;
  try {
    db::OpenOptions options;
    options.create_if_missing = false;
    options.recover_interrupted = false;
    db::ResultsStore store = db::ResultsStore::open(db, options);
    const std::vector<db::RunSummary> runs = store.history();
    if (runs.empty()) return std::nullopt;
    return store.run(runs[0].id).steps.size();
  } catch (const db::DbError&) {
    return std::nullopt;
  }
}

// The site and the limits of every station file the fixtures write for hilt sim's world.
inline constexpr const char* kSimSiteAndLimits =
    "site:\n  latitude_deg: 40.0\n  longitude_deg: 116.0\n"
    "  height_m: 50.0\n  table_zero_azimuth_deg: 0.0\n"
    "limits:\n  outer: {max_rate_dps: 60, max_accel_dps2: 100}\n"
    "  middle: {max_rate_dps: 60, max_accel_dps2: 100}\n"
    "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n";

// The simulated world every fixture's hilt sim runs: the site and the unit's true delays.
inline std::vector<std::string> sim_world_args(double time_scale = kTimeScale) {
  return {"--time-scale",    std::to_string(time_scale),
          "--lat",           "40",
          "--lon",           "116",
          "--height",        "50",
          "--encoder-delay", "3.5e-4",
          "--accel-delay",   "5.2e-4"};
}

// How the unit's stream reaches hilt.
enum class UnitLine { kPty, kPtyByIdLink, kTcp };

class HiltSimRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    port_ = free_port();
    const UnitLine line = unit_line();
    const bool rtu = table_over_rtu();
    std::vector<std::string> sim_args{
        kHilt, "sim", line == UnitLine::kTcp ? "--rins-tcp=0" : "--rins-pty",
        rtu ? "--modbus-rtu" : "--modbus-port=" + std::to_string(port_)};
    for (const std::string& a : sim_world_args(time_scale())) sim_args.push_back(a);
    const std::filesystem::path by_id = dir_ / "usb-RINS_SN-LINK-1-if00-port0";
    if (line == UnitLine::kPtyByIdLink) {
      sim_args.push_back("--pty-link");
      sim_args.push_back(by_id.string());
    }
    for (const std::string& a : extra_sim_args()) sim_args.push_back(a);
    sim_ = std::make_unique<ChildProcess>(sim_args);
    const std::optional<std::string> pty = sim_->read_line(10s);
    ASSERT_TRUE(pty) << "hilt sim printed no device path: " << sim_->err();
    pty_ = *pty;
    std::string unit_link = "serial:" + pty_ + "?baud=460800";
    if (line == UnitLine::kTcp) {
      ASSERT_THAT(pty_, HasSubstr("tcp:127.0.0.1:"));
      unit_link = pty_;
    } else {
      ASSERT_THAT(pty_, HasSubstr("/dev/pts/"));
    }
    if (line == UnitLine::kPtyByIdLink) unit_link = "serial:" + by_id.string() + "?baud=460800";
    std::string table = "  type: modbus_tcp\n  host: 127.0.0.1\n  port: " + std::to_string(port_);
    if (rtu) {
      const std::optional<std::string> spec = sim_->read_line(10s);
      ASSERT_TRUE(spec && spec->starts_with("modbus-rtu:/dev/pts/")) << sim_->err();
      table = "  type: modbus_rtu\n  device: " + spec->substr(11) +
              "\n  baud: 115200\n  parity: E\n  data_bits: 8\n  stop_bits: 1";
    } else {
      ASSERT_TRUE(eventually([&] { return port_open(port_); }, 5s))
          << "no Modbus server on port " << port_;
    }
    station_ = dir_ / "station.yaml";
    std::ofstream(station_) << "station: hilt-sim-test\n"
                               "description: hilt sim over Modbus and a pty\n"
                               "turntable:\n"
                            << table
                            << "\n  unit_id: 1\n  timeout_ms: 500\n  retries: 2\n  map: TT-MB-1\n"
                            << watch_line() << "unit:\n  link: " << unit_link << "\n"
                            << kSimSiteAndLimits;
    db_ = dir_ / "hilt.db";
  }
  void TearDown() override {
    if (sim_) {
      sim_->signal(SIGTERM);
      sim_->wait(5s);
    }
    sim_.reset();
  }

  virtual std::vector<std::string> extra_sim_args() const { return {}; }
  virtual UnitLine unit_line() const { return UnitLine::kPty; }
  // The table over Modbus RTU on hilt sim's pty (--modbus-rtu) instead of Modbus TCP.
  virtual bool table_over_rtu() const { return false; }
  virtual double time_scale() const { return kTimeScale; }
  // true: the station watches the heartbeat for another host for kQuickWatchMs before enabling,
  // not the 600 ms default (docs/turntable.md), for the runs whose point is a drill elsewhere.
  virtual bool quick_foreign_master_watch() const { return false; }
  std::string watch_line() const {
    if (!quick_foreign_master_watch()) return "";
    return "  foreign_master_watch_ms: " + std::to_string(kQuickWatchMs) + "\n";
  }

  // The table as the server reports it, once it answers again (a rebooted controller is back
  // after --tt-reboot-s).
  turntable::TurntableStatus table_status() {
    turntable::ModbusOptions o = station::modbus_options(station::load_station(station_));
    o.response_timeout_s = 0.3;
    turntable::TurntableStatus status;
    EXPECT_TRUE(eventually(
        [&] {
          try {
            turntable::ModbusTurntable table(o);
            status = table.status();
            return true;
          } catch (const Error&) {
            return false;
          }
        },
        15s, 100ms))
        << "the controller never answered again";
    return status;
  }

  // After an abort: the table stands, and stays standing (nothing is commanded afterwards).
  void expect_table_stopped_for_good() {
    const turntable::TurntableStatus first = table_status();
    EXPECT_FALSE(first.any_moving);
    EXPECT_FALSE(first.remote_enabled);
    std::this_thread::sleep_for(300ms);  // an interval to compare over, not a wait for a condition
    const turntable::TurntableStatus later = table_status();
    for (int k = 0; k < turntable::kAxisCount; ++k) {
      const auto i = static_cast<std::size_t>(k);
      EXPECT_NEAR(later.axes[i].position_deg, first.axes[i].position_deg, 1e-3) << k;
    }
  }

  std::vector<std::string> run_args() const {
    return {kHilt,  "run",        "ci-acceptance", "--station", station_.string(),
            "--db", db_.string(), "--unit",        "SN-LINK-1", "--operator",
            "ci",   "--yes"};
  }

  testing::TempDir tmp_{"hilt-sim-link"};
  const std::filesystem::path dir_ = tmp_.path();
  std::filesystem::path station_, db_;
  int port_ = 0;
  std::string pty_;
  std::unique_ptr<ChildProcess> sim_;
};

}  // namespace hilt
