// Batches on the in-process simulated rig (docs/batch.md): several units on one table, one run
// each, one batch UUID; the table's steps once for all, the units' steps concurrently; each unit's
// estimates bit for bit those of a single-unit run of the same simulated unit and seed; a unit that
// fails ends its own run, an abort ends them all. The command line as an operator types it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "harness/run/run_job.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/file_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::run {
namespace {

using ::testing::HasSubstr;

// Every recorded measurement of a run, by step and name.
std::map<std::string, double> measurements(const db::RunRecord& run) {
  std::map<std::string, double> out;
  for (const db::StepRecord& s : run.steps)
    for (const db::MeasurementRecord& m : s.measurements)
      out[s.name + "/" + m.measurement.name] = m.measurement.value;
  return out;
}

std::string capture_sha256(const db::RunRecord& run) {
  for (const db::ArtifactRecord& a : run.artifacts)
    if (a.artifact.kind == "capture") {
      const std::vector<std::uint8_t> bytes = testing::read_bytes(a.artifact.path);
      return sha256_hex(
          std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    }
  return "";
}

const db::RunRecord* of_unit(const std::vector<db::RunRecord>& runs, const std::string& serial) {
  for (const db::RunRecord& r : runs)
    if (r.summary.unit_serial == serial) return &r;
  return nullptr;
}

TEST(BatchRun, ThreeUnitsOneBatchTheThirdFailsItsCompensableRange) {
  testing::TempDir tmp("hilt-batch-cli");
  const auto db = tmp.path() / "hilt.db";
  const auto r = testing::run_program({kHilt, "run", "--sim-units", "3", "--sim-encoder-delay",
                                       "3.5e-4,2.0e-4,3e-3", "--unit", "BA-1", "--unit", "BA-2",
                                       "--unit", "BA-3", "--db", db.string(), "--yes", "--junit",
                                       (tmp.path() / "batch.xml").string()});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("BATCH NOT PASSED: 2 of 3 units passed"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("C +BA-3 +3 +FAIL: step 4 \\(estimate"));
  EXPECT_THAT(r.err, HasSubstr("hilt run [B BA-2]: step 1/"));  // each socket's lines labelled
  // JUnit: one testsuite per run of the batch.
  std::ifstream junit_file(tmp.path() / "batch.xml");
  const std::string junit{std::istreambuf_iterator<char>(junit_file), {}};
  std::size_t suites = 0;
  for (auto at = junit.find("<testsuite "); at != std::string::npos;
       at = junit.find("<testsuite ", at + 1))
    ++suites;
  EXPECT_EQ(suites, 3u);
  // The batch's page: a verdict tile per socket, a link to each run's report.
  const std::string::size_type at = r.out.find("batch report: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string page_path = r.out.substr(at + 14, r.out.find('\n', at) - at - 14);
  std::ifstream page_file(page_path);
  const std::string page{std::istreambuf_iterator<char>(page_file), {}};
  EXPECT_THAT(page, HasSubstr("2 of 3 units passed"));
  EXPECT_THAT(
      page, ::testing::ContainsRegex("data-socket=\"C\"><td>C</td><td>BA-3</td><td>3</td><td><span "
                                     "class=\"tile fail\">FAIL</span>"));
  EXPECT_THAT(page, HasSubstr("<a href=\"run-2/run-2-report.html\">run 2 report</a>"));

  db::ResultsStore store = db::ResultsStore::open(db);
  std::vector<db::RunRecord> runs;
  for (const db::RunSummary& s : store.history()) runs.push_back(store.run(s.id));
  ASSERT_EQ(runs.size(), 3u);
  const std::string batch = runs[0].summary.batch_uuid;
  EXPECT_EQ(batch.size(), 36u);
  const std::map<std::string, std::pair<std::string, double>> want = {
      {"BA-1", {"A", 3.5e-4}}, {"BA-2", {"B", 2.0e-4}}, {"BA-3", {"C", 3e-3}}};
  for (const auto& [serial, socket_delay] : want) {
    const db::RunRecord* run = of_unit(runs, serial);
    ASSERT_NE(run, nullptr) << serial;
    EXPECT_EQ(run->summary.batch_uuid, batch) << serial;
    EXPECT_EQ(run->summary.socket, socket_delay.first) << serial;
    EXPECT_NE(run->uuid, batch);
    EXPECT_EQ(run->batch.size(), 3u);
    // Each its own delay, estimated: the acceptance grade's 0.5 us target.
    const double dt_ge = measurements(*run).at("estimate asynchronies/dt_ge_s");
    EXPECT_NEAR(dt_ge, socket_delay.second, 2e-6) << serial;
  }
  EXPECT_EQ(of_unit(runs, "BA-1")->summary.status, RunStatus::kPassed);
  EXPECT_EQ(of_unit(runs, "BA-2")->summary.status, RunStatus::kPassed);
  const db::RunRecord& third = *of_unit(runs, "BA-3");
  EXPECT_EQ(third.summary.status, RunStatus::kFailed);
  EXPECT_THAT(third.summary.reason, HasSubstr("estimate asynchronies"));
  for (const db::StepRecord& s : third.steps)
    for (const db::MeasurementRecord& m : s.measurements)
      if (m.measurement.verdict == Verdict::kFail) {
        EXPECT_EQ(m.measurement.name, "dt_ge_s");  // the compensable range, |x| <= 2 ms
        EXPECT_EQ(m.measurement.high, 2e-3);
      }

  const auto listed =
      testing::run_program({kHilt, "history", "--db", db.string(), "--batch", batch.substr(0, 13)});
  EXPECT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("socket C of batch " + batch.substr(0, 13)));
  const auto shown = testing::run_program(
      {kHilt, "show", std::to_string(of_unit(runs, "BA-2")->summary.id), "--db", db.string()});
  EXPECT_THAT(shown.out, HasSubstr("batch      " + batch + ", socket B of 3:"));
  EXPECT_THAT(shown.out, ::testing::ContainsRegex("socket C +run [0-9]+ +BA-3 +failed"));
  // The trend split by socket: one chart each, socket C's unit the one with 3 ms.
  const auto trend =
      testing::run_program({kHilt, "trend", "dt_ge_s", "--step", "estimate asynchronies",
                            "--by-socket", "--db", db.string()});
  EXPECT_EQ(trend.exit_code, 0) << trend.err;
  EXPECT_THAT(trend.out, HasSubstr("socket A:\ntrend of dt_ge_s"));
  EXPECT_THAT(trend.out, HasSubstr("(socket C)\n  1 values"));
  EXPECT_THAT(trend.out, ::testing::ContainsRegex("socket C:\n[^\n]*\n[^\n]*\n  value 0.00299"));
  const auto one =
      testing::run_program({kHilt, "trend", "dt_ge_s", "--step", "estimate asynchronies",
                            "--socket", "B", "--json", "--db", db.string()});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const nlohmann::json points = nlohmann::json::parse(one.out)["points"];
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0]["socket"], "B");
  EXPECT_EQ(points[0]["unit"], "BA-2");
}

// In-process: run_batch with one face per socket, as the CLI and the panel use it.
class BatchJob : public ::testing::Test {
 protected:
  struct Face : RunEvents {
    std::function<void(const procedures::ProgressUpdate&)> on_step;
    void step_started(const procedures::ProgressUpdate& u) override {
      if (on_step) on_step(u);
    }
  };

  BatchOutcome run_batch_of(RunRequest request) {
    request.db_path = dir_ / "hilt.db";
    std::mutex m;
    return run_batch(request, [&](const SocketFace& which) -> RunEvents& {
      const std::lock_guard<std::mutex> lock(m);
      Face& f = faces_[which.socket];
      if (on_step_) f.on_step = [this, s = which.socket](const auto& u) { on_step_(s, u); };
      return f;
    });
  }
  db::RunRecord record(db::RunId id) { return db::ResultsStore::open(dir_ / "hilt.db").run(id); }

  testing::TempDir tmp_{"hilt-batch"};
  const std::filesystem::path dir_ = tmp_.path();
  std::map<std::string, Face> faces_;
  std::function<void(const std::string&, const procedures::ProgressUpdate&)> on_step_;
};

TEST_F(BatchJob, EachUnitsEstimatesAreThoseOfItsSingleRunBitForBit) {
  RunRequest batch;
  batch.procedure = "ci-acceptance";
  batch.sim_units = 3;
  const BatchOutcome b = run_batch_of(batch);
  ASSERT_EQ(b.runs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    RunRequest single;
    single.procedure = "ci-acceptance";
    single.sim.seed = 1 + k;  // socket k's unit: seed 1 + k
    single.db_path = dir_ / ("single-" + std::to_string(k) + ".db");
    Face face;
    const RunOutcome one = run_job(single, face);
    const db::RunRecord a = record(b.runs[k].run);
    const db::RunRecord s = db::ResultsStore::open(single.db_path).run(one.run);
    EXPECT_EQ(a.summary.unit_serial, "SIM-" + std::to_string(1 + k));
    EXPECT_EQ(a.summary.status, RunStatus::kPassed);
    EXPECT_EQ(measurements(a), measurements(s)) << "socket " << b.runs[k].socket;
    EXPECT_EQ(capture_sha256(a), capture_sha256(s));
    EXPECT_EQ(capture_sha256(a).size(), 64u);
    EXPECT_TRUE(s.summary.batch_uuid.empty());  // a run on its own is no batch
  }
  EXPECT_NE(measurements(record(b.runs[0].run)), measurements(record(b.runs[1].run)));
  EXPECT_EQ(b.status(), RunStatus::kPassed);
}

TEST_F(BatchJob, AUnitStandingWrongEndsItsOwnRunAndTheOthersPass) {
  std::ofstream(dir_ / "fixture.yaml") << R"(station: fixture
turntable: {type: simulated}
units:
  - {socket: A, link: sim}
  - {socket: B, link: sim, mounting: {yaw_deg: 90}}
  - {socket: C, link: sim}
)" << kSimSiteAndLimits;
  RunRequest request;
  request.procedure = "ci-acceptance";
  request.station_file = dir_ / "fixture.yaml";
  request.unit_serials = {"SN-A", "SN-B", "SN-C"};
  // C's unit is really a quarter turn off its socket; B's stands as its socket's drawing says.
  request.sim_sockets.assign(3, sim::SimOptions{});
  for (std::size_t k = 0; k < 3; ++k) request.sim_sockets[k].seed = 1 + k;
  request.sim_sockets[2].table_zero_error_deg = 90;
  const BatchOutcome b = run_batch_of(request);
  ASSERT_EQ(b.runs.size(), 3u);
  EXPECT_EQ(b.runs[0].result.status, RunStatus::kPassed) << b.runs[0].result.reason;
  EXPECT_EQ(b.runs[1].result.status, RunStatus::kPassed)  // judged against ENU + its 90 deg
      << b.runs[1].result.reason;
  EXPECT_EQ(b.runs[2].result.status, RunStatus::kFailed);
  EXPECT_THAT(b.runs[2].result.reason, HasSubstr("remaining steps skipped"));
  EXPECT_EQ(b.runs[2].result.steps.size(), 1u);
  const db::RunRecord c = record(b.runs[2].run);
  EXPECT_NEAR(measurements(c).at("attitude ENU/heading_error_deg"), 90, 0.05);
  EXPECT_NEAR(measurements(record(b.runs[1].run)).at("attitude ENU/heading_error_deg"), 0, 0.05);
  EXPECT_EQ(b.status(), RunStatus::kFailed);
}

TEST_F(BatchJob, ASignalInOneUnitsSchemeAbortsEveryRun) {
  RunRequest request;
  request.procedure = "ci-acceptance";
  request.sim_units = 3;
  std::atomic<int> stop{0};
  request.stop_signal = &stop;
  on_step_ = [&](const std::string& socket, const procedures::ProgressUpdate& u) {
    if (socket == "B" && u.step_index == 2) stop = 15;  // SIGTERM as the scheme starts
  };
  const BatchOutcome b = run_batch_of(request);
  ASSERT_EQ(b.runs.size(), 3u);
  for (const RunOutcome& r : b.runs) {
    EXPECT_EQ(r.result.status, RunStatus::kAborted) << r.socket;
    EXPECT_THAT(r.result.reason, HasSubstr("SIGTERM")) << r.socket;
    EXPECT_EQ(record(r.run).summary.status, RunStatus::kAborted);
  }
  EXPECT_EQ(b.status(), RunStatus::kAborted);
}

TEST_F(BatchJob, AnEmptySocketHasNoRunAndBadSerialListsAreRefusedBeforeAnything) {
  RunRequest request;
  request.procedure = "ci-acceptance";
  request.sim_units = 3;
  request.unit_serials = {"X-1", "-", "X-3"};
  const BatchOutcome b = run_batch_of(request);
  ASSERT_EQ(b.runs.size(), 2u);
  EXPECT_EQ(b.runs[0].socket, "A");
  EXPECT_EQ(b.runs[1].socket, "C");
  EXPECT_EQ(b.runs[1].batch_uuid, b.runs[0].batch_uuid);

  const std::size_t recorded = db::ResultsStore::open(dir_ / "hilt.db").history().size();
  const auto refused = [&](std::vector<std::string> serials, const std::string& why) {
    RunRequest bad = request;
    bad.unit_serials = std::move(serials);
    try {
      run_batch_of(bad);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
  };
  refused({"X-1", "X-2"}, "2 unit serial numbers for the 3 sockets of station sim (A, B, C)");
  refused({"X-1", "X-1", "X-3"}, "unit X-1 is given for two sockets");
  refused({"-", "-", "-"}, "every socket is empty");
  RunRequest lists = request;
  lists.sim_sockets.assign(2, sim::SimOptions{});
  try {
    run_batch_of(lists);
    ADD_FAILURE() << "two sim units for three sockets";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("give 2 values for the 3 sockets"));
  }
  EXPECT_EQ(db::ResultsStore::open(dir_ / "hilt.db").history().size(), recorded);
}

}  // namespace
}  // namespace hilt::run
