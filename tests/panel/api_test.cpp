// The panel's API over a real station: a real results database and real runs on the in-process
// simulated rig through the same run engine as `hilt run`; no HTTP (the server's checks are tested
// through a browser and raw sockets in tests/browser).
#include "harness/panel/api.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "db/fleet/sync.hpp"
#include "harness/report/record_formats.hpp"
#include "harness/report/report.hpp"
#include "harness/run/batch_rigs.hpp"
#include "tests/db/temp_dir.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::panel {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class PanelApiTest : public ::testing::Test {
 protected:
  PanelApiTest() {
    setup_.station = station::default_sim_station();
    setup_.db_path = dir_.file("hilt.db");
    setup_.report_writer = report::write_end_of_run_report;
    setup_.stop_signal = &no_signal_;
  }

  void open(double time_scale = 0) {
    setup_.sim_time_scale = time_scale;
    panel_ = std::make_unique<StationPanel>(setup_, [](bool) {});
    api_ = std::make_unique<Api>(*panel_, control_, false);
  }

  ApiReply call(const std::string& method, const std::string& target, const json& body,
                Client& client, bool with_csrf = true) {
    ApiRequest r;
    r.method = method;
    const auto q = target.find('?');
    r.path = target.substr(0, q);
    r.query = q == std::string::npos ? "" : target.substr(q + 1);
    r.body = body.is_null() ? "" : body.dump();
    r.content_type = "application/json";
    r.csrf = with_csrf ? client.csrf : "";
    r.client = &client;
    return api_->handle(r);
  }
  json state() { return api_->state(1); }

  void wait_idle(int timeout_s = 120) {
    ASSERT_TRUE(testing::eventually([&] { return !panel_->running(); },
                                    std::chrono::seconds(timeout_s), std::chrono::milliseconds(20)))
        << "the run did not end";
  }

  testing::TempDir dir_;
  std::atomic<int> no_signal_{0};
  PanelSetup setup_;
  Control control_;
  std::unique_ptr<StationPanel> panel_;
  std::unique_ptr<Api> api_;
};

const json kStart = {{"serial", "SN-API-1"}, {"operator", "Ann"}, {"procedure", "ci-acceptance"}};

TEST_F(PanelApiTest, OnlyTheControllingBrowserWithItsCsrfTokenChangesState) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  Client& b = control_.client(std::nullopt, "127.0.0.1:1002");
  EXPECT_EQ(call("POST", "/api/control", {{"action", "take"}}, a).status, 200);
  EXPECT_EQ(call("POST", "/api/control", {{"action", "take"}}, b).status, 409);
  EXPECT_EQ(call("POST", "/api/runs", kStart, b).status, 403);         // a viewer
  EXPECT_EQ(call("POST", "/api/runs", kStart, a, false).status, 403);  // no CSRF token
  ApiRequest form;  // what a cross-site form could send
  form.method = "POST";
  form.path = "/api/runs";
  form.content_type = "application/x-www-form-urlencoded";
  form.csrf = a.csrf;
  form.client = &a;
  EXPECT_EQ(api_->handle(form).status, 415);
  EXPECT_EQ(call("POST", "/api/abort", json::object(), b).status, 403);
  EXPECT_FALSE(panel_->running());
  EXPECT_TRUE(panel_->store().history({}).empty());
  // Explicit take-over moves control; the old controller is a viewer.
  EXPECT_EQ(call("POST", "/api/control", {{"action", "takeover"}}, b).status, 200);
  EXPECT_TRUE(control_.controls(b));
  EXPECT_EQ(call("POST", "/api/runs", kStart, a).status, 403);
  EXPECT_EQ(state()["control"]["holder"], b.tag);
  EXPECT_EQ(state()["control"]["holder_address"], "127.0.0.1:1002");
}

TEST_F(PanelApiTest, StartIsValidatedAtTheFieldAndNothingIsRecorded) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  auto field_of = [&](json body) {
    const ApiReply r = call("POST", "/api/runs", body, a);
    EXPECT_EQ(r.status, 400) << r.body;
    return json::parse(r.body);
  };
  json bad = kStart;
  bad["serial"] = "SN 1<script>";
  json e = field_of(bad);
  EXPECT_EQ(e["field"], "serial");
  EXPECT_THAT(e["error"].get<std::string>(), HasSubstr("only letters, digits"));
  bad["serial"] = std::string(65, 'S');
  EXPECT_THAT(field_of(bad)["error"].get<std::string>(),
              HasSubstr("at most 64 characters (got 65)"));
  bad = kStart;
  bad["operator"] = "  ";
  EXPECT_EQ(field_of(bad)["field"], "operator");
  bad["operator"] = "Ann\x01";
  EXPECT_EQ(field_of(bad)["field"], "operator");
  bad = kStart;
  bad["procedure"] = "../etc/passwd";
  EXPECT_EQ(field_of(bad)["field"], "procedure");
  bad = kStart;
  bad["serial"] = 42;
  EXPECT_EQ(field_of(bad)["field"], "serial");
  ApiRequest r;
  r.method = "POST";
  r.path = "/api/runs";
  r.body = R"({"serial": "SN-1", "operator": ")"
           "\xff\xfe"
           R"(", "procedure": "ci-acceptance"})";
  r.content_type = "application/json";
  r.csrf = a.csrf;
  r.client = &a;
  const ApiReply not_utf8 = api_->handle(r);
  EXPECT_EQ(not_utf8.status, 400) << not_utf8.body;
  r.body = "{not json";
  r.content_type = "application/json";
  r.csrf = a.csrf;
  r.client = &a;
  EXPECT_EQ(api_->handle(r).status, 400);
  EXPECT_TRUE(panel_->store().history({}).empty());
  EXPECT_FALSE(panel_->running());
}

TEST_F(PanelApiTest, ARunFromThePanelIsRecordedAndReportedLikeOneFromTheCli) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  json start = kStart;
  start["serial"] = "  SN-API-1 \r\n";  // a scanner's blanks are trimmed
  ASSERT_EQ(call("POST", "/api/runs", start, a).status, 202);
  EXPECT_EQ(call("POST", "/api/runs", kStart, a).status, 409);  // one run at a time
  wait_idle();
  const json run = state()["run"];
  ASSERT_TRUE(run.is_object()) << state().dump();
  EXPECT_EQ(run["phase"], "finished");
  EXPECT_EQ(run["status"], "passed") << run.dump();
  EXPECT_EQ(run["unit"], "SN-API-1");
  EXPECT_EQ(run["failing"].size(), 0u);
  ASSERT_TRUE(run["report"].is_string());
  const db::RunId id = run["id"].get<db::RunId>();
  EXPECT_EQ(run["report"], "/runs/" + std::to_string(id) + "/report");
  const ApiReply report = call("GET", run["report"].get<std::string>(), nullptr, a);
  EXPECT_EQ(report.status, 200);
  EXPECT_EQ(report.content_type, "text/html; charset=utf-8");
  EXPECT_THAT(report.body, HasSubstr("SN-API-1"));
  // The API's record is `hilt show --json`'s, with who started it and from where.
  std::ostringstream shown;
  report::write_run_json(shown, panel_->store().run(id));
  EXPECT_EQ(call("GET", "/api/runs/" + std::to_string(id), nullptr, a).body, shown.str());
  const db::RunRecord record = panel_->store().run(id);
  ASSERT_GE(record.events.size(), 1u);
  EXPECT_EQ(record.events[0].event.kind, "start");
  EXPECT_EQ(record.events[0].event.actor, "Ann");
  EXPECT_EQ(record.events[0].event.client, "127.0.0.1:1001 (panel client " + a.tag + ")");
  bool has_capture = false;
  for (const auto& art : record.artifacts) has_capture |= art.artifact.kind == "capture";
  EXPECT_TRUE(has_capture);
  // History: this station's runs, filtered; the CSV export has its measurements.
  const json history = json::parse(call("GET", "/api/history?unit=SN-API-1", nullptr, a).body);
  ASSERT_EQ(history["runs"].size(), 1u);
  EXPECT_EQ(history["runs"][0]["status"], "passed");
  EXPECT_EQ(json::parse(call("GET", "/api/history?status=failed", nullptr, a).body)["runs"].size(),
            0u);
  EXPECT_EQ(
      json::parse(call("GET", "/api/history?before=2000-01-01", nullptr, a).body)["runs"].size(),
      0u);
  const ApiReply csv = call("GET", "/api/history.csv?unit=SN-API-1", nullptr, a);
  EXPECT_EQ(csv.content_type, "text/csv; charset=utf-8");
  EXPECT_THAT(csv.body, HasSubstr("dt_ge_s"));
  EXPECT_THAT(csv.body, HasSubstr("SN-API-1"));
}

TEST_F(PanelApiTest, AbortFromThePanelStopsTheRunAndRecordsWho) {
  open(/*time_scale=*/20);  // a run that lasts long enough to be aborted mid-way
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  ASSERT_EQ(call("POST", "/api/runs", kStart, a).status, 202);
  EXPECT_TRUE(testing::eventually(
      [&] { return state()["run"]["current"].is_object() && state()["run"]["table"].is_object(); },
      std::chrono::seconds(30), std::chrono::milliseconds(20)));
  ASSERT_TRUE(state()["run"]["table"].is_object()) << state().dump();
  EXPECT_EQ(state()["run"]["phase"], "running");
  EXPECT_EQ(state()["run"]["table"]["axes"].size(), 3u);
  ASSERT_EQ(call("POST", "/api/abort", {{"operator", "Zoe Supervisor"}}, a).status, 202);
  wait_idle(30);
  const json run = state()["run"];
  EXPECT_EQ(run["status"], "aborted");
  EXPECT_THAT(run["reason"].get<std::string>(),
              HasSubstr("aborted by the operator Zoe Supervisor"));
  const db::RunRecord record = panel_->store().run(run["id"].get<db::RunId>());
  ASSERT_EQ(record.events.size(), 2u);
  EXPECT_EQ(record.events[1].event.kind, "abort");
  EXPECT_EQ(record.events[1].event.actor, "Zoe Supervisor");
  EXPECT_THAT(record.events[1].event.client, HasSubstr("127.0.0.1:1001"));
  EXPECT_EQ(call("POST", "/api/abort", json::object(), a).status, 409);  // nothing to abort
}

TEST_F(PanelApiTest, BadHistoryFiltersAreClearErrorsAndGetsChangeNothing) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  auto error_of = [&](const std::string& target) {
    const ApiReply r = call("GET", target, nullptr, a);
    EXPECT_EQ(r.status, 400) << target;
    return json::parse(r.body)["error"].get<std::string>();
  };
  EXPECT_THAT(error_of("/api/history?status=great"), HasSubstr("great"));
  EXPECT_THAT(error_of("/api/history?since=yesterday"), HasSubstr("yesterday"));
  EXPECT_THAT(error_of("/api/history?limit=5000"), HasSubstr("limit"));
  EXPECT_THAT(error_of("/api/history?unit=%zz"), HasSubstr("malformed"));
  EXPECT_EQ(call("GET", "/api/runs/999", nullptr, a).status, 404);
  EXPECT_EQ(call("GET", "/runs/999/report", nullptr, a).status, 404);
  for (const char* get : {"/api/runs", "/api/abort", "/api/control", "/api/prompt"})
    EXPECT_EQ(call("GET", get, nullptr, a).status, 404) << get;
  EXPECT_EQ(call("DELETE", "/api/runs/1", nullptr, a).status, 405);
  EXPECT_FALSE(control_.held());
  EXPECT_FALSE(panel_->running());
  EXPECT_TRUE(panel_->store().history({}).empty());
}

// The outbox of fleet replication, as `hilt sync --status --json` prints it, in the pushed state
// and at /api/fleet: a real sync to a closed port fails and the panel shows why.
TEST_F(PanelApiTest, FleetSyncStatusShowsPendingRunsAndTheLastError) {
  open();
  EXPECT_EQ(state().at("fleet").at("configured"), false);
  EXPECT_EQ(state().at("fleet").at("pending"), 0);
  EXPECT_TRUE(state().at("fleet").at("last_attempt_utc").is_null());
  panel_.reset();

  setup_.fleet = fleet::FleetTarget{"postgresql://hilt@127.0.0.1:1/fleet", "station file"};
  open();
  db::ResultsStore& store = panel_->store();
  const db::RunId run = store.begin_run(db::testing::sample_run_start(store));
  store.finish_run(run, RunStatus::kPassed, "");
  const fleet::FleetTarget target = *setup_.fleet;
  fleet::SyncOptions options;
  options.connect.connect_timeout_s = 2;
  EXPECT_THROW(fleet::sync(store, target, options), fleet::FleetError);

  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  const ApiReply reply = call("GET", "/api/fleet", nullptr, a);
  ASSERT_EQ(reply.status, 200) << reply.body;
  const json fleet = json::parse(reply.body);
  EXPECT_EQ(fleet.at("configured"), true);
  EXPECT_EQ(fleet.at("server"), "postgresql://hilt@127.0.0.1:1/fleet");
  EXPECT_EQ(fleet.at("pending"), 1);
  EXPECT_EQ(fleet.at("ok"), false);
  EXPECT_TRUE(fleet.at("last_success_utc").is_null());
  EXPECT_THAT(fleet.at("last_error").get<std::string>(), HasSubstr("cannot connect"));
  EXPECT_EQ(state().at("fleet"), fleet);
}

// A batch on hardware whose links cannot be opened (closed loopback ports) stops before anything
// is recorded; every socket shows the run failed with the engine's reason.
TEST_F(PanelApiTest, ABatchThatCannotStartShowsEverySocketFailedAndRecordsNothing) {
  const std::filesystem::path file = dir_.file("closed.yaml");
  std::ofstream(file) << "station: closed-batch\n"
                         "turntable: {type: modbus_tcp, host: 127.0.0.1, port: 1, unit_id: 1, "
                         "timeout_ms: 200, retries: 0, map: TT-MB-1}\n"
                         "units:\n  - {socket: A, link: 'tcp:127.0.0.1:2'}\n"
                         "  - {socket: B, link: 'tcp:127.0.0.1:3'}\n"
                         "site: {latitude_deg: 40.0, longitude_deg: 116.0, height_m: 50.0, "
                         "table_zero_azimuth_deg: 0.0}\n"
                         "limits:\n  outer: {max_rate_dps: 60, max_accel_dps2: 100}\n"
                         "  middle: {max_rate_dps: 60, max_accel_dps2: 100}\n"
                         "  inner: {max_rate_dps: 60, max_accel_dps2: 100}\n";
  setup_.station = station::load_station(file);
  setup_.station_file = file;
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  ASSERT_EQ(
      call("POST", "/api/runs",
           {{"serials", {"BA-1", "BA-2"}}, {"operator", "Ann"}, {"procedure", "ci-acceptance"}}, a)
          .status,
      202);
  wait_idle(60);
  const json s = state();
  ASSERT_EQ(s["sockets"].size(), 2u) << s.dump();
  for (const json& socket : s["sockets"]) {
    EXPECT_EQ(socket["run"]["phase"], "failed") << s.dump();
    EXPECT_EQ(socket["run"]["status"], "error");
    EXPECT_FALSE(socket["run"]["reason"].get<std::string>().empty());
    EXPECT_EQ(socket["run"]["reason"], s["sockets"][0]["run"]["reason"]);
  }
  EXPECT_THAT(s["run"]["reason"].get<std::string>(),
              HasSubstr("socket A of station closed-batch: cannot connect to tcp:127.0.0.1:2"));
  EXPECT_EQ(s["sockets"][1]["run"]["unit"], "BA-2");
  EXPECT_EQ(s["run"], s["sockets"][0]["run"]);
  EXPECT_TRUE(panel_->store().history({}).empty());
}

// A batch (docs/batch.md): three units on the simulated table, one serial each.
class PanelBatchTest : public PanelApiTest {
 protected:
  PanelBatchTest() {
    run::RunRequest three;
    three.sim_units = 3;
    setup_.station = run::request_station(three);
    setup_.sim_units = 3;
    // Sockets A and B pass, C's encoder is late beyond ci-acceptance's dt_ge limit (2 ms).
    setup_.sim_sockets.assign(3, sim::SimOptions{});
    const double delays[] = {3.5e-4, 2.0e-4, 3e-3};
    for (std::size_t k = 0; k < 3; ++k) {
      setup_.sim_sockets[k].seed = 1 + k;
      setup_.sim_sockets[k].encoder_delay_s = delays[k];
    }
  }
  json start_batch(std::vector<std::string> serials) {
    return {{"serials", serials}, {"operator", "Ann"}, {"procedure", "ci-acceptance"}};
  }
};

TEST_F(PanelBatchTest, StartsOneRunPerSocketEachWithItsOwnStateAndVerdict) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  const json session = json::parse(call("GET", "/api/session", nullptr, a).body);
  EXPECT_EQ(session["station"]["sockets"], json({"A", "B", "C"}));
  ASSERT_EQ(call("POST", "/api/runs", start_batch({"BA-1", " BA-2\r\n", "BA-3"}), a).status, 202);
  const json live = state();
  ASSERT_EQ(live["sockets"].size(), 3u) << live.dump();
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(live["sockets"][k]["socket"], std::string(1, static_cast<char>('A' + k)));
    EXPECT_EQ(live["sockets"][k]["run"]["unit"], "BA-" + std::to_string(k + 1));
  }
  EXPECT_EQ(live["run"]["unit"], "BA-1");  // socket A's, as on a station of one socket
  EXPECT_EQ(call("POST", "/api/runs", start_batch({"BA-4", "BA-5", "BA-6"}), a).status, 409);
  wait_idle();

  const json done = state();
  const char* statuses[] = {"passed", "passed", "failed"};
  std::set<db::RunId> ids;
  for (std::size_t k = 0; k < 3; ++k) {
    const json& run = done["sockets"][k]["run"];
    ASSERT_TRUE(run.is_object()) << done.dump();
    EXPECT_EQ(run["phase"], "finished");
    EXPECT_EQ(run["status"], statuses[k]) << run["unit"] << ": " << run["reason"];
    EXPECT_EQ(run["unit"], "BA-" + std::to_string(k + 1));
    EXPECT_EQ(run["socket"], std::string(1, static_cast<char>('A' + k)));
    EXPECT_EQ(run["batch_uuid"], done["sockets"][0]["run"]["batch_uuid"]);
    EXPECT_EQ(run["batch"].size(), 3u);
    ids.insert(run["id"].get<db::RunId>());
  }
  EXPECT_EQ(ids.size(), 3u);  // three runs, three records
  EXPECT_EQ(done["sockets"][0]["run"]["batch_uuid"].get<std::string>().size(), 36u);
  EXPECT_EQ(done["run"], done["sockets"][0]["run"]);
  // C failed on dt_ge alone.
  const json& failing = done["sockets"][2]["run"]["failing"];
  ASSERT_EQ(failing.size(), 1u) << failing.dump();
  EXPECT_EQ(failing[0]["name"], "dt_ge_s");
  EXPECT_NEAR(failing[0]["value"].get<double>(), 3e-3, 2e-4);

  // History: every run with its batch and socket; the panel groups them by batch_uuid.
  const json history = json::parse(call("GET", "/api/history", nullptr, a).body);
  ASSERT_EQ(history["runs"].size(), 3u);
  std::set<std::string> sockets;
  for (const json& row : history["runs"]) {
    EXPECT_EQ(row["batch_uuid"], done["run"]["batch_uuid"]);
    sockets.insert(row["socket"].get<std::string>());
  }
  EXPECT_EQ(sockets, (std::set<std::string>{"A", "B", "C"}));

  // After a restart the panel shows the newest batch again, each run at its socket.
  panel_.reset();
  open();
  const json reopened = state();
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_EQ(reopened["sockets"][k]["run"]["status"], statuses[k]) << reopened.dump();
}

TEST_F(PanelBatchTest, OneAbortEndsEveryRunOfTheBatchAndAnEmptySocketHasNone) {
  open(/*time_scale=*/20);  // long enough to be aborted mid-way
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  ASSERT_EQ(call("POST", "/api/runs", start_batch({"BA-1", "", "BA-3"}), a).status, 202);
  const auto on = [&](const json& socket) {
    return socket["run"].is_object() && socket["run"]["phase"] == "running" &&
           socket["run"]["current"].is_object();
  };
  ASSERT_TRUE(testing::eventually(
      [&] {
        const json s = state();
        return on(s["sockets"][0]) && on(s["sockets"][2]);
      },
      std::chrono::seconds(30), std::chrono::milliseconds(20)))
      << state().dump();
  EXPECT_TRUE(state()["sockets"][1]["run"].is_null());
  ASSERT_EQ(call("POST", "/api/abort", {{"operator", "Zoe Supervisor"}}, a).status, 202);
  wait_idle(30);
  const json done = state();
  EXPECT_TRUE(done["sockets"][1]["run"].is_null());
  for (std::size_t k : {0u, 2u}) {
    const json& run = done["sockets"][k]["run"];
    EXPECT_EQ(run["status"], "aborted") << run.dump();
    EXPECT_THAT(run["reason"].get<std::string>(),
                HasSubstr("aborted by the operator Zoe Supervisor"));
    EXPECT_EQ(run["batch"].size(), 2u);
  }
  EXPECT_EQ(panel_->store().history({}).size(), 2u);  // nothing recorded for socket B
}

TEST_F(PanelBatchTest, APromptIsAskedOnceForTheBatchAndEveryRunRecordsTheAnswer) {
  const std::string procedure = dir_.file("mount-check.yaml").string();
  std::ofstream(procedure) << "procedure: mount-check\nversion: \"1\"\nsteps:\n"
                              "  - prompt: {message: \"Units mounted and cabled?\"}\n"
                              "  - wait: {duration_s: 5}\n";
  setup_.station.procedures.allowed.push_back(procedure);
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  json start = start_batch({"BA-1", "BA-2", "BA-3"});
  start["procedure"] = procedure;
  ASSERT_EQ(call("POST", "/api/runs", start, a).status, 202);
  // Every run reaches the prompt; one face asks it, the others wait for its answer.
  const auto asking = [&] {
    std::vector<json> prompts;
    const json now = state();  // kept: a range-for over a temporary's member would dangle
    for (const json& socket : now["sockets"])
      if (socket["run"].is_object() && socket["run"]["prompt"].is_object())
        prompts.push_back(socket["run"]["prompt"]);
    return prompts;
  };
  ASSERT_TRUE(testing::eventually([&] { return !asking().empty(); }, std::chrono::seconds(30),
                                  std::chrono::milliseconds(20)));
  const std::vector<json> prompts = asking();
  ASSERT_EQ(prompts.size(), 1u);
  EXPECT_EQ(prompts[0]["message"], "Units mounted and cabled?");
  EXPECT_EQ(call("POST", "/api/prompt", {{"id", 99}, {"answer", "continue"}}, a).status, 409);
  const ApiReply answered =
      call("POST", "/api/prompt", {{"id", prompts[0]["id"]}, {"answer", "continue"}}, a);
  ASSERT_EQ(answered.status, 200) << answered.body;
  wait_idle();
  const json done = state();
  for (const json& socket : done["sockets"]) {
    const json& run = socket["run"];
    EXPECT_EQ(run["status"], "passed") << run.dump();
    const db::RunRecord record = panel_->store().run(run["id"].get<db::RunId>());
    ASSERT_EQ(record.events.size(), 2u) << run.dump();
    EXPECT_EQ(record.events[1].event.kind, "prompt");
    EXPECT_EQ(record.events[1].event.actor, "Ann");
    EXPECT_EQ(record.events[1].event.detail, "\"Units mounted and cabled?\": continue");
  }
}

TEST_F(PanelBatchTest, BadSerialListsAreRefusedAtTheSocketsField) {
  open();
  Client& a = control_.client(std::nullopt, "127.0.0.1:1001");
  control_.take(a);
  auto refused = [&](const json& body) {
    const ApiReply r = call("POST", "/api/runs", body, a);
    EXPECT_EQ(r.status, 400) << r.body;
    return json::parse(r.body);
  };
  json e = refused(start_batch({"BA-1", "BA-2"}));
  EXPECT_EQ(e["field"], "serials");
  EXPECT_THAT(e["error"].get<std::string>(), HasSubstr("3 sockets (A, B, C)"));
  EXPECT_THAT(e["error"].get<std::string>(), HasSubstr("(got 2)"));
  e = refused(start_batch({"BA-1", "BA-2", " BA-1 "}));
  EXPECT_EQ(e["field"], "serial-C");
  EXPECT_EQ(e["error"], "socket C: BA-1 is in socket A too (one unit, one socket)");
  e = refused(start_batch({"BA-1", "BA 2", "BA-3"}));
  EXPECT_EQ(e["field"], "serial-B");
  EXPECT_THAT(e["error"].get<std::string>(), HasSubstr("socket B: only letters, digits"));
  e = refused(start_batch({"-", " ", ""}));
  EXPECT_EQ(e["field"], "serial");
  EXPECT_THAT(e["error"].get<std::string>(), HasSubstr("at least one unit"));
  json body = start_batch({"BA-1", "BA-2", "BA-3"});
  body["serials"][1] = 7;
  EXPECT_EQ(refused(body)["field"], "serials");
  body = start_batch({"BA-1", "BA-2", "BA-3"});
  body["serial"] = "BA-1";
  EXPECT_EQ(refused(body)["field"], "serials");
  EXPECT_TRUE(panel_->store().history({}).empty());
  EXPECT_FALSE(panel_->running());
}

}  // namespace
}  // namespace hilt::panel
