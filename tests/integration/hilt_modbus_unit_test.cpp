// A Modbus unit (ICD RINS-MB-1) end to end, every part a real process on real links: `hilt sim`
// serving the unit over Modbus TCP (and RTU on a pty) beside its serial stream, `hilt capture`
// and `hilt run` reading it. The Modbus capture of a CI-sized acceptance run holds the NAV frames
// of a serial capture of the same run byte for byte and `hilt analyze` gives identical estimates;
// dropped and late replies lose nothing; a unit restart is noted in the sidecar; 230400 baud RTU
// is refused before anything is opened. The captures of `hilt run` carry the link's counters and
// events in their sidecars as `hilt capture`'s do.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/verdict.hpp"
#include "db/results_store.hpp"
#include "harness/station/station.hpp"
#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/stream_parser.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/file_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using testing::read_bytes;
using testing::read_json;
using testing::run_program;
using namespace std::chrono_literals;

const std::string kHilt = HILT_EXE;

// NAV payloads by counter, in the order of the file.
struct Navs final : rins_io::FrameHandler {
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id != static_cast<std::uint8_t>(rins_io::MessageId::kNav)) return;
    const std::uint32_t c = rins_io::decode_nav(f.payload.first<84>()).counter;
    order.push_back(c);
    payload[c].assign(f.payload.begin(), f.payload.end());
  }
  std::vector<std::uint32_t> order;
  std::map<std::uint32_t, std::vector<std::uint8_t>> payload;
};

Navs parse(const std::filesystem::path& p) {
  Navs n;
  rins_io::StreamParser parser(n);
  parser.feed(read_bytes(p));
  parser.finish();
  return n;
}

// The NAV frames of `navs` with counters first..last, as a capture file.
void write_range(const Navs& navs, std::uint32_t first, std::uint32_t last,
                 const std::filesystem::path& out) {
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t c : navs.order)
    if (c >= first && c <= last) rins_io::append_frame(0x01, navs.payload.at(c), bytes);
  std::ofstream(out, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

std::string station_text(int table_port, const std::string& unit_link) {
  return "station: sim-modbus-unit-test\n"
         "description: hilt sim with a Modbus unit\n"
         "turntable:\n  type: modbus_tcp\n  host: 127.0.0.1\n  port: " +
         std::to_string(table_port) +
         "\n  unit_id: 1\n  timeout_ms: 500\n  retries: 2\n  map: TT-MB-1\n"
         "unit:\n  link: " +
         unit_link +
         "\nsite:\n  latitude_deg: 40.0\n  longitude_deg: 116.0\n  height_m: 50.0\n"
         "  table_zero_azimuth_deg: 0.0\n"
         "limits:\n  outer: {max_rate_dps: 60, max_accel_dps2: 100}\n"
         "  middle: {max_rate_dps: 60, max_accel_dps2: 100}\n"
         "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n";
}

// hilt sim with the unit on a TCP serial stream and on Modbus (and the table on Modbus TCP when
// `table` is set); the lines it printed: serial stream, unit Modbus spec, table.
struct Sim {
  explicit Sim(std::vector<std::string> extra, bool table = false) {
    std::vector<std::string> args{kHilt, "sim", "--rins-tcp", "0"};
    if (table) args.insert(args.end(), {"--modbus-port", "0"});
    args.insert(args.end(), extra.begin(), extra.end());
    process = std::make_unique<ChildProcess>(args);
    for (int i = 0; i < (table ? 3 : 2); ++i) {
      const std::optional<std::string> line = process->read_line(10s);
      if (!line) throw std::runtime_error("hilt sim printed no link: " + process->err());
      lines.push_back(*line);
    }
  }
  ~Sim() {
    process->signal(SIGTERM);
    process->wait(10s);
  }
  int table_port() const { return std::stoi(lines.at(2).substr(lines.at(2).rfind(':') + 1)); }
  std::unique_ptr<ChildProcess> process;
  std::vector<std::string> lines;
};

TEST(HiltModbusUnit, TheStationFileNamesAModbusUnit) {
  const station::Station station =
      station::load_station(std::string(HILT_SOURCE_DIR) + "/stations/sim-modbus-unit.yaml");
  const auto spec = rins_io::parse_link_spec(station.unit_link);
  ASSERT_TRUE(std::holds_alternative<rins_io::ModbusSettings>(spec));
  EXPECT_EQ(std::get<rins_io::ModbusSettings>(spec).endpoint.port, 1503);
}

TEST(HiltModbusUnit, CiAcceptancePassesAndMatchesASerialCaptureOfTheSameRun) {
  testing::TempDir tmp("hilt-mb-run");
  const auto dir = tmp.path();
  // 100x: 20 000 records/s, polled two at a time; the FIFO's 20 s are 0.2 s of wall time to
  // spare (17.8 s a run at 50x, 10.2 s at 100x; 200x took 6.4 s but a whole core).
  Sim sim({"--unit-modbus-port", "0", "--time-scale", "100"}, true);
  ASSERT_THAT(sim.lines[1], HasSubstr("modbus-tcp:127.0.0.1:"));
  ChildProcess serial(
      {kHilt, "capture", "--link", sim.lines[0], "--out", (dir / "serial.rins").string()});
  std::ofstream(dir / "station.yaml") << station_text(sim.table_port(), sim.lines[1]);
  ChildProcess run(
      {kHilt, "run", "ci-acceptance", "--station", (dir / "station.yaml").string(), "--db",
       (dir / "hilt.db").string(), "--unit", "SN-MB-1", "--operator", "ci", "--yes"},
      {.cwd = dir});
  const std::optional<int> code = run.wait(300s);
  ASSERT_TRUE(code) << "hilt run did not finish";
  EXPECT_EQ(*code, 0) << run.out() << run.err();
  EXPECT_THAT(run.out(), HasSubstr("\nPASS\n"));
  serial.signal(SIGINT);
  ASSERT_EQ(serial.wait(10s), 0) << serial.err();

  // The run's capture (over Modbus) against the serial capture: the same NAV payloads.
  const auto modbus_capture = dir / "hilt-runs" / "run-1" / "capture.rins";
  const Navs over_modbus = parse(modbus_capture);
  const Navs over_serial = parse(dir / "serial.rins");
  ASSERT_GT(over_modbus.order.size(), 50'000u);
  for (std::size_t i = 1; i < over_modbus.order.size(); ++i)
    ASSERT_EQ(over_modbus.order[i], over_modbus.order[i - 1] + 1) << "at " << i;
  for (const auto& [counter, payload] : over_modbus.payload) {
    const auto it = over_serial.payload.find(counter);
    ASSERT_NE(it, over_serial.payload.end()) << "counter " << counter << " not on the serial line";
    ASSERT_EQ(payload, it->second) << "counter " << counter;
  }
  // hilt analyze on the same span of each: identical estimates.
  const std::uint32_t first = over_modbus.order.front(), last = over_modbus.order.back();
  write_range(over_modbus, first, last, dir / "a-modbus.rins");
  write_range(over_serial, first, last, dir / "a-serial.rins");
  const auto a = run_program({kHilt, "analyze", (dir / "a-modbus.rins").string()});
  const auto b = run_program({kHilt, "analyze", (dir / "a-serial.rins").string()});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto estimates = [](std::string text) { return text.substr(text.find('\n') + 1); };
  EXPECT_THAT(a.out, HasSubstr("gyro-encoder delay dt_ge = 3"));
  EXPECT_EQ(estimates(a.out), estimates(b.out));
}

TEST(HiltModbusUnit, DroppedAndLateRepliesLoseNothingAndTheSidecarSaysSo) {
  testing::TempDir tmp("hilt-mb-drills");
  Sim sim({"--unit-modbus-port", "0", "--unit-modbus-drop-replies", "0.1",
           "--unit-modbus-reply-delay", "0.08,0.05"});
  const auto out = tmp.path() / "c.rins";
  const auto r = run_program({kHilt, "capture", "--link", sim.lines[1] + "&timeout=0.05", "--out",
                              out.string(), "--duration", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json side = read_json(tmp.path() / "c.json");
  EXPECT_EQ(side["link"]["type"], "modbus-tcp");
  EXPECT_GT(side["stats"]["frames"]["nav"].get<int>(), 600);
  EXPECT_EQ(side["stats"]["frames"]["counter_gaps"], 0);
  EXPECT_EQ(side["link_stats"]["records_lost"], 0);
  EXPECT_GT(side["link_stats"]["failed_polls"].get<int>(), 5);
  EXPECT_TRUE(side["link_events"].empty());
}

TEST(HiltModbusUnit, AUnitRestartIsNotedInTheSidecarAndTheCaptureStaysReadable) {
  testing::TempDir tmp("hilt-mb-restart");
  Sim sim({"--unit-modbus-port", "0", "--unit-restart-at", "4", "--time-scale", "4"});
  const auto out = tmp.path() / "c.rins";
  const auto r = run_program(
      {kHilt, "capture", "--link", sim.lines[1], "--out", out.string(), "--duration", "2.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json side = read_json(tmp.path() / "c.json");
  EXPECT_EQ(side["link_stats"]["restarts"], 1);
  ASSERT_EQ(side["link_events"].size(), 1u);
  EXPECT_EQ(side["link_events"][0]["kind"], "unit_restart");
  EXPECT_GT(side["link_events"][0]["byte_offset"].get<std::uint64_t>(), 0u);
  const auto decoded = run_program({kHilt, "decode", out.string()});
  EXPECT_EQ(decoded.exit_code, 0) << decoded.err;
  EXPECT_EQ(side["stats"]["frames"]["crc_errors"], 0);
  EXPECT_EQ(side["stats"]["frames"]["counter_gaps"], 1);  // the new stream
}

// A short procedure for the runs with drills: one fast scheme (about 27 s of rig time) captured,
// its link statistics judged.
const char* kShortProcedure = R"(procedure: modbus-unit-drill
version: "1.0"
description: one fast scheme, captured; the link's frame loss judged
steps:
  - scheme:
      inner_rates_dps: [60]
      cycles: 1
      outer_rate_dps: 60
      outer_angle_deg: 30
      rest_s: 1
  - estimate:
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
)";

// The sidecar's link events other than the run's own commands and their replies (a Modbus unit's
// commands are events there: its line carries no frame for them).
nlohmann::json stream_events(const nlohmann::json& side) {
  nlohmann::json out = nlohmann::json::array();
  for (const nlohmann::json& e : side.value("link_events", nlohmann::json::array()))
    if (e["kind"] != "command" && e["kind"] != "command_reply") out.push_back(e);
  return out;
}

int events_of_kind(const nlohmann::json& side, const std::string& kind) {
  int n = 0;
  for (const nlohmann::json& e : side.value("link_events", nlohmann::json::array()))
    n += e["kind"] == kind;
  return n;
}

// `hilt run` of kShortProcedure against `sim`, in `dir`; its exit code, output and run record.
struct ShortRun {
  ShortRun(const Sim& sim, const std::filesystem::path& dir) {
    std::ofstream(dir / "station.yaml") << station_text(sim.table_port(), sim.lines[1]);
    std::ofstream(dir / "drill.yaml") << kShortProcedure;
    ChildProcess run(
        {kHilt, "run", (dir / "drill.yaml").string(), "--station", (dir / "station.yaml").string(),
         "--db", (dir / "hilt.db").string(), "--unit", "SN-MB-2", "--operator", "ci", "--yes"},
        {.cwd = dir});
    code = run.wait(240s);
    out = run.out() + run.err();
    db::ResultsStore store = db::ResultsStore::open(dir / "hilt.db");
    record = store.run(store.history().at(0).id);
    side = read_json(dir / "hilt-runs" / "run-1" / "capture.json");
  }
  double measured(const std::string& name) const {
    for (const db::StepRecord& s : record.steps)
      for (const db::MeasurementRecord& m : s.measurements)
        if (m.measurement.name == name) return m.measurement.value;
    return -1;
  }
  std::optional<int> code;
  std::string out;
  db::RunRecord record;
  nlohmann::json side;
};

TEST(HiltModbusUnit, ARunsCaptureSidecarHasTheLinksCountersThroughDroppedAndLateReplies) {
  testing::TempDir tmp("hilt-mb-run-drills");
  // 2 % dropped and 1 % late by 50 ms: about 100 failed polls, and the poller still outruns the
  // unit's 1000 records/s at 5 times real time (the FIFO's 20 s are 4 s of wall time to spare).
  // Over TCP a failed poll costs its 50 ms timeout and a reconnect, so at 10 % and 5 % the poller
  // fell behind even at real time (about 146 records/s of 200) and the run waited for the backlog
  // (46 s; 4 % and 2 % by 80 ms held 300 records/s, 21.7 s a run; now 7 s).
  Sim sim({"--unit-modbus-port", "0", "--unit-modbus-drop-replies", "0.02",
           "--unit-modbus-reply-delay", "0.05,0.01", "--time-scale", "5"},
          true);
  const ShortRun run(sim, tmp.path());
  ASSERT_TRUE(run.code) << "hilt run did not finish";
  EXPECT_EQ(*run.code, 0) << run.out;
  const nlohmann::json& side = run.side;
  EXPECT_EQ(side["link"]["type"], "modbus-tcp");
  EXPECT_GT(side["stats"]["frames"]["nav"].get<int>(), 20 * 200);
  EXPECT_EQ(side["stats"]["frames"]["counter_gaps"], 0);
  EXPECT_EQ(side["link_stats"]["records"], side["stats"]["frames"]["nav"]);  // of the capture
  EXPECT_EQ(side["link_stats"]["records_lost"], 0);
  EXPECT_GT(side["link_stats"]["failed_polls"].get<int>(), 50);  // 3 % of about 500 polls/s
  EXPECT_TRUE(stream_events(side).empty()) << side["link_events"];
  // SET_SCHEME and START_SCHEME: written to the command block and answered, as sidecar events;
  // the capture holds the re-framed records only (no ACK frame the line never carried).
  EXPECT_GE(events_of_kind(side, "command"), 2) << side["link_events"];
  EXPECT_EQ(events_of_kind(side, "command_reply"), 2) << side["link_events"];
  EXPECT_EQ(side["stats"]["frames"]["other"], 0);
  EXPECT_EQ(run.measured("frame_loss_pct"), 0.0);
}

TEST(HiltModbusUnit, AUnitRestartInARunStopsItAndItsCaptureSidecarSaysWhere) {
  testing::TempDir tmp("hilt-mb-run-restart");
  Sim sim({"--unit-modbus-port", "0", "--unit-restart-at", "12", "--time-scale", "10"}, true);
  const ShortRun run(sim, tmp.path());
  ASSERT_TRUE(run.code) << "hilt run did not finish";
  std::cerr << "[restart] hilt run exit " << *run.code << ": "
            << to_string(run.record.summary.status) << " " << run.record.summary.reason << '\n';
  const nlohmann::json& side = run.side;
  EXPECT_EQ(side["link_stats"]["restarts"], 1);
  const nlohmann::json events = stream_events(side);
  ASSERT_EQ(events.size(), 1u) << side["link_events"];
  const nlohmann::json& restart = events[0];
  EXPECT_EQ(restart["kind"], "unit_restart");
  // The capture ends at the restart (the run stops at its byte), on a frame boundary: the bytes
  // before it are whole frames.
  const auto offset = restart["byte_offset"].get<std::uint64_t>();
  EXPECT_GT(offset, 0u);
  ASSERT_EQ(offset, side["bytes"].get<std::uint64_t>());
  const std::vector<std::uint8_t> bytes = read_bytes(tmp.path() / "hilt-runs/run-1/capture.rins");
  Navs before;
  rins_io::StreamParser parser(before);
  parser.feed(std::span(bytes).first(offset));
  parser.finish();
  EXPECT_EQ(parser.stats().bytes_skipped, 0u);
  EXPECT_GT(parser.stats().nav, 200u);
  EXPECT_EQ(side["stats"]["frames"]["counter_gaps"], 0);  // nothing of the new stream
  // The run stops there (docs/turntable.md, drill 10: nothing measured across a restart holds),
  // saying where; the link's own event is the only restart in the sidecar (the counters of the
  // new stream do not decide it again).
  EXPECT_EQ(run.record.summary.status, RunStatus::kAborted);
  EXPECT_THAT(run.record.summary.reason, HasSubstr("the unit restarted: boot id"));
}

TEST(HiltModbusUnit, RtuOverAPtyAt460800CarriesTheStreamAnd230400IsRefused) {
  testing::TempDir tmp("hilt-mb-rtu");
  Sim sim({"--unit-modbus-rtu"});
  ASSERT_THAT(sim.lines[1], HasSubstr("modbus-rtu:/dev/pts/"));
  ASSERT_THAT(sim.lines[1], HasSubstr("baud=460800"));
  const auto out = tmp.path() / "c.rins";
  const auto r = run_program(
      {kHilt, "capture", "--link", sim.lines[1], "--out", out.string(), "--duration", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json side = read_json(tmp.path() / "c.json");
  EXPECT_GT(side["stats"]["frames"]["nav"].get<int>(), 300);
  EXPECT_EQ(side["stats"]["frames"]["counter_gaps"], 0);

  std::string slow = sim.lines[1];
  slow.replace(slow.find("460800"), 6, "230400");
  const auto refused =
      run_program({kHilt, "capture", "--link", slow, "--out", (tmp.path() / "s.rins").string()});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("at most 154 records/s, less than the unit's 200 Hz NAV"));
  EXPECT_THAT(refused.err, HasSubstr("use baud=460800"));
  EXPECT_FALSE(std::filesystem::exists(tmp.path() / "s.rins"));
}

}  // namespace
}  // namespace hilt
