// A Modbus unit (RINS-MB-1) that fails in the middle of a scheme of a `hilt run` against `hilt
// sim` over real loopback links (the drill matrix's fixture, with the unit on Modbus TCP): the
// unit answers exception 4 to everything, or falls silent. The run ends ABORTED with the cause in
// words naming the registers or the link, the table stopped and not commanded again (read back on
// the TT-MB-1 server), no hang (bounded), and the capture intact up to the failure. The time from
// the failure to the end of the run is printed (docs/rins-link.md, docs/turntable.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/sha256.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"

namespace hilt {
namespace {

constexpr auto kBound = 150s;              // wall time of one run
constexpr double kFailAt = 150;            // rig seconds after the unit's first record: mid-scheme
constexpr std::uint32_t kCounter0 = 1000;  // --counter-start

struct UnitDrill {
  std::string name;
  std::vector<std::string> sim_args;
  std::vector<std::string> causes;  // what the run's reason must say
  std::string sim_log;              // hilt sim's line when the drill begins
};

void PrintTo(const UnitDrill& d, std::ostream* os) { *os << d.name; }

const std::vector<UnitDrill>& drills() {
  static const std::vector<UnitDrill> d = {
      {"UnitAnswersException4",
       {"--unit-modbus-fail-at", std::to_string(kFailAt)},
       {"Modbus unit on modbus-tcp:127.0.0.1:", "registers 300-301", "exception 4"},
       "sim unit: failing at"},
      {"UnitFallsSilent",
       {"--unit-modbus-silent-at", std::to_string(kFailAt)},
       {"unit link lost: no NAV frame for 2", "modbus-tcp:127.0.0.1:"},
       "sim unit: silent at"},
  };
  return d;
}

class ModbusUnitDrillTest : public HiltSimRunTest, public ::testing::WithParamInterface<UnitDrill> {
 protected:
  std::vector<std::string> extra_sim_args() const override {
    std::vector<std::string> a{"--unit-modbus-port", "0", "--counter-start",
                               std::to_string(kCounter0)};
    for (const std::string& s : GetParam().sim_args) a.push_back(s);
    return a;
  }
  double time_scale() const override { return kModbusUnitTimeScale; }
  bool quick_foreign_master_watch() const override { return true; }
  // The fixture's station names the unit's pty; this one names its Modbus port instead.
  void SetUp() override {
    HiltSimRunTest::SetUp();
    if (HasFatalFailure()) return;
    const std::optional<std::string> spec = sim_->read_line(10s);
    ASSERT_TRUE(spec) << sim_->err();
    ASSERT_THAT(*spec, HasSubstr("modbus-tcp:127.0.0.1:"));
    std::ifstream in(station_);
    std::string text{std::istreambuf_iterator<char>(in), {}};
    const std::string serial = "serial:" + pty_ + "?baud=460800";
    text.replace(text.find(serial), serial.size(), *spec);
    std::ofstream(station_) << text;
  }
};

TEST_P(ModbusUnitDrillTest, TheRunAbortsWithTheTableStoppedAndTheCaptureIntact) {
  const UnitDrill& drill = GetParam();
  ChildProcess run(run_args());
  // When the unit starts failing (hilt sim says so), then when the run has ended.
  std::optional<std::chrono::steady_clock::time_point> failed_at;
  const bool ended = eventually(
      [&] {
        if (!failed_at && sim_->err().find(drill.sim_log) != std::string::npos)
          failed_at = std::chrono::steady_clock::now();
        return run.wait(0ms).has_value();
      },
      kBound, 5ms);
  ASSERT_TRUE(ended) << drill.name << ": hilt run hung (no end within the bound)";
  const auto ended_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(failed_at) << "the drill never began: " << sim_->err();
  const double detect_s = std::chrono::duration<double>(ended_at - *failed_at).count();
  RecordProperty("failure_to_end_s", std::to_string(detect_s));
  std::cerr << "[unit drill " << drill.name << "] run ended " << detect_s
            << " s after the unit's failure\n";
  EXPECT_LT(detect_s, 10.0);

  EXPECT_EQ(run.wait(0ms), 2) << run.out() << run.err();
  db::ResultsStore store = db::ResultsStore::open(db_);
  const std::vector<db::RunSummary> runs = store.history();
  ASSERT_EQ(runs.size(), 1u) << run.out() << run.err();
  const db::RunRecord record = store.run(runs[0].id);
  EXPECT_EQ(record.summary.status, RunStatus::kAborted);
  for (const std::string& cause : drill.causes)
    EXPECT_THAT(record.summary.reason, HasSubstr(cause));
  std::cerr << "[unit drill " << drill.name << "] " << record.summary.reason << '\n';

  // The table stands, and stays standing: nothing is commanded after the abort.
  expect_table_stopped_for_good();

  // The capture: recorded, intact, contiguous up to the failure.
  int captures = 0;
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind != "capture") continue;
    ++captures;
    ASSERT_TRUE(std::filesystem::exists(a.artifact.path)) << a.artifact.path;
    EXPECT_EQ(a.artifact.sha256, sha256_file_hex(a.artifact.path)) << a.artifact.path;
    const auto decoded = testing::run_program({kHilt, "decode", "--json", a.artifact.path});
    ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
    const nlohmann::json d = nlohmann::json::parse(decoded.out);
    EXPECT_EQ(d["frames"]["crc_errors"], 0);
    EXPECT_EQ(d["frames"]["counter_gaps"], 0);
    const double last = d["counter_last"].get<double>();
    EXPECT_LT(last, kCounter0 + kFailAt * 200);         // nothing served after the failure
    EXPECT_GT(last, kCounter0 + (kFailAt - 10) * 200);  // ... and everything shortly before
    std::ifstream side_in(std::filesystem::path(a.artifact.path).replace_extension(".json"));
    const nlohmann::json side = nlohmann::json::parse(side_in);
    EXPECT_EQ(side["complete"], true);
    EXPECT_THAT(side["end_reason"].get<std::string>(), HasSubstr("aborted"));
    EXPECT_EQ(side["link_stats"]["records_lost"], 0);
    EXPECT_EQ(side["link_stats"]["records"], d["frames"]["nav"]);
  }
  EXPECT_EQ(captures, 1);
}

INSTANTIATE_TEST_SUITE_P(UnitDrills, ModbusUnitDrillTest, ::testing::ValuesIn(drills()),
                         [](const ::testing::TestParamInfo<UnitDrill>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace hilt
