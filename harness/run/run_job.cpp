#include "harness/run/run_job.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "core/version.hpp"
#include "db/measurement_text.hpp"
#include "harness/run/analysis.hpp"
#include "harness/run/db_recorder.hpp"
#include "harness/run/fleet_after_run.hpp"
#include "harness/run/hardware_rig.hpp"
#include "harness/run/progress_display.hpp"
#include "harness/station/station.hpp"
#include "procedures/loader.hpp"

namespace hilt::harness::run {

namespace {

bool is_simulated(const Station& station) {
  return station.turntable.kind == TurntableKind::kSimulated || station.unit_link == "sim";
}

// The table's value: 4 significant digits, as a test engineer reads it (hilt show has them all).
std::string format_value(const procedures::Judged& j) {
  if (j.measured.is_bool && !std::isnan(j.measured.value))
    return j.measured.value != 0 ? "true" : "false";
  std::string text = db::format_number(j.measured.value, 4);
  if (!j.measured.unit.empty()) text += " " + j.measured.unit;
  return text;
}

std::string format_limit(const procedures::Judged& j) {
  return db::format_limit(j.low, j.high, j.expected);
}

// Next to the database: hilt.db -> hilt-runs/run-<id>/ (another database, another folder). A
// folder left by an older database of the same name is not reused.
std::filesystem::path run_directory(const std::filesystem::path& db_path, db::RunId run) {
  const std::filesystem::path db_abs = std::filesystem::absolute(db_path);
  const std::filesystem::path base = db_abs.parent_path() / (db_abs.stem().string() + "-runs");
  std::filesystem::path dir = base / ("run-" + std::to_string(run));
  for (int n = 2; std::filesystem::exists(dir); ++n)
    dir = base / ("run-" + std::to_string(run) + "." + std::to_string(n));
  return dir;
}

// The engine's prompt and abort hooks over the face's RunEvents; records who answered and who
// aborted with the run.
class OperatorHooks {
 public:
  OperatorHooks(RunEvents& events, db::ResultsStore& store, db::RunId run)
      : events_(events), store_(store), run_(run) {}

  procedures::PromptAnswer prompt(const std::string& message) {
    const PromptReply reply = events_.prompt(message);
    const bool abort = reply.answer == procedures::PromptAnswer::kAbort;
    store_.add_run_event(run_, {"prompt", reply.by.name, reply.by.client,
                                "\"" + message + "\": " + (abort ? "abort" : "continue")});
    if (abort) {
      aborted_ = true;  // the abort is this answer: not recorded twice
      throw procedures::AbortError(describe(reply.by) + " stopped the run at \"" + message + "\"");
    }
    return procedures::PromptAnswer::kContinue;
  }

  std::optional<std::string> abort_request() {
    const std::optional<Actor> by = events_.abort_requested();
    if (!by) return std::nullopt;
    std::string reason = "aborted by " + describe(*by);
    if (!aborted_) store_.add_run_event(run_, {"abort", by->name, by->client, reason});
    aborted_ = true;
    return reason;
  }

 private:
  static std::string describe(const Actor& a) {
    return "the operator " + a.name + " (" + a.client + ")";
  }

  RunEvents& events_;
  db::ResultsStore& store_;
  db::RunId run_;
  bool aborted_ = false;
};

}  // namespace

void print_verdict_table(const procedures::RunResult& result, std::ostream& out) {
  std::size_t step_w = 4, name_w = 11, value_w = 5, limit_w = 5;
  for (const procedures::StepResult& s : result.steps)
    for (const procedures::Judged& j : s.measurements) {
      if (j.verdict == Verdict::kNone) continue;
      step_w = std::max(step_w, s.name.size());
      name_w = std::max(name_w, j.measured.name.size());
      value_w = std::max(value_w, format_value(j).size());
      limit_w = std::max(limit_w, format_limit(j).size());
    }
  auto row = [&](const std::string& a, const std::string& b, const std::string& c,
                 const std::string& d, const std::string& e) {
    out << std::left << std::setw(static_cast<int>(step_w)) << a << "  "
        << std::setw(static_cast<int>(name_w)) << b << "  " << std::right
        << std::setw(static_cast<int>(value_w)) << c << "  " << std::left
        << std::setw(static_cast<int>(limit_w)) << d << "  " << e << '\n';
  };
  row("step", "measurement", "value", "limit", "verdict");
  for (const procedures::StepResult& s : result.steps) {
    for (const procedures::Judged& j : s.measurements) {
      if (j.verdict == Verdict::kNone) continue;
      std::string verdict = j.verdict == Verdict::kPass ? "pass" : "FAIL";
      if (!j.note.empty() && j.verdict == Verdict::kFail) verdict += " (" + j.note + ")";
      row(s.name, j.measured.name, format_value(j), format_limit(j), verdict);
    }
  }
}

RunOutcome run_job(const RunRequest& request, std::ostream& out) {
  // Ctrl-C / SIGTERM from the first moment: during the set-up below it cancels the run before
  // anything is recorded or moves; later the engine sees it at its next poll and stops the rig.
  // (Installed here, not at the first step: a shell's background job inherits SIGINT ignored,
  // and a signal that came while it still was would have been lost.)
  std::optional<ScopedStopSignals> own_signals;
  if (!request.stop_signal) own_signals.emplace();
  const std::atomic<int>& stop_signal =
      request.stop_signal ? *request.stop_signal : own_signals->received();
  ProgressDisplay terminal(stderr, request.terminal_progress, request.interactive);
  RunEvents& events = request.events ? *request.events : terminal;

  // 1. Everything validated before anything moves or is recorded.
  const Station station =
      request.station_file ? load_station(*request.station_file) : default_sim_station();
  const procedures::Procedure procedure =
      procedures::resolve_procedure(request.procedure, station.limits);

  // 2. The database (runs left running by a dead process become interrupted here).
  db::ResultsStore store = db::ResultsStore::open(db::resolve_database_path(request.db_path));
  for (db::RunId id : store.open_report().interrupted_runs)
    std::cerr << "hilt run: run " << id
              << " was left running by a process that is gone: marked interrupted\n";

  // 3. The rig (opening the unit's link may fail: still nothing recorded).
  std::unique_ptr<procedures::Rig> rig;
  if (is_simulated(station))
    rig = std::make_unique<SimRig>(request.sim, station);
  else
    rig = HardwareRig::from_station(station);

  // 4. The run row, before the first motion.
  if (const int sig = stop_signal.load(); sig != 0) {
    throw Error(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : "SIGTERM") +
                " before the run started: nothing recorded, nothing moved");
  }
  const db::StationId station_id =
      store.upsert_station({station.id, station.description, station.sha256});
  std::string serial = request.unit_serial.value_or("");
  if (serial.empty())
    serial = is_simulated(station) ? "SIM-" + std::to_string(request.sim.seed) : "UNKNOWN";
  const db::UnitId unit_id = store.upsert_unit({serial, request.unit_model});
  const db::ProcedureId procedure_id =
      store.upsert_procedure({procedure.name, procedure.version, procedure.sha256, procedure.text});
  db::RunStart start;
  start.unit = unit_id;
  start.station = station_id;
  start.procedure = procedure_id;
  const char* user = std::getenv("USER");
  start.operator_name = request.operator_name.value_or(user ? user : "unknown");
  start.software_version = kVersion;
  start.git_hash = kGitHash;
  RunOutcome outcome;
  outcome.run = store.begin_run(start);
  outcome.run_dir = run_directory(store.path(), outcome.run);
  store.add_run_event(outcome.run, {"start", start.operator_name, request.client, ""});

  std::cerr << "hilt run: run " << outcome.run << ": " << procedure.name << " " << procedure.version
            << " (" << procedure.source << ", sha256 " << procedure.sha256.substr(0, 12)
            << ") on station " << station.id << ", unit " << serial << ", database "
            << store.path().string() << '\n';

  // 5. The procedure.
  RunStarted started{outcome.run, procedure.name,      procedure.version, {},
                     serial,      start.operator_name, station.id};
  for (const procedures::Step& step : procedure.steps) started.steps.push_back(step.name);
  events.run_started(started);
  OperatorHooks hooks(events, store, outcome.run);
  procedures::EngineOptions options;
  options.site = {station.site.latitude_deg, station.site.longitude_deg, station.site.height_m,
                  station.site.table_zero_azimuth_deg};
  options.capture_dir = outcome.run_dir;
  options.analyser = estimation_analyser();
  if (events.interactive())
    options.prompt = [&](const std::string& message) { return hooks.prompt(message); };
  options.abort_request = [&] { return hooks.abort_request(); };
  options.stop_signal = &stop_signal;
  DbRecorder recorder(store, outcome.run);
  try {
    outcome.result = procedures::run_procedure(procedure, *rig, recorder, events, options);
  } catch (const std::exception& e) {
    // The recorder itself failed (the rig is already safe): record what we can.
    outcome.result.status = RunStatus::kError;
    outcome.result.reason = e.what();
  }
  store.finish_run(outcome.run, outcome.result.status, outcome.result.reason);

  // 6. Report and verdict.
  if (request.report_writer) {
    try {
      // The writer records the report as the run's `report` artifact.
      outcome.report = request.report_writer(store, outcome.run, outcome.run_dir);
    } catch (const std::exception& e) {
      std::cerr << "hilt run: the report could not be written: " << e.what() << '\n';
    }
  }
  out << "run " << outcome.run << ": " << procedure.name << " " << procedure.version << ", unit "
      << serial << ", station " << station.id << "\n\n";
  print_verdict_table(outcome.result, out);
  out << '\n';
  switch (outcome.result.status) {
    case RunStatus::kPassed:
      out << "PASS\n";
      outcome.exit_code = 0;
      break;
    case RunStatus::kFailed:
      out << "FAIL: " << outcome.result.reason << '\n';
      outcome.exit_code = 1;
      break;
    case RunStatus::kAborted:
      out << "ABORTED: " << outcome.result.reason << '\n';
      outcome.exit_code = 2;
      break;
    case RunStatus::kError:
    case RunStatus::kRunning:  // the engine never ends a run running or interrupted
    case RunStatus::kInterrupted:
      out << "ERROR: " << outcome.result.reason << '\n';
      outcome.exit_code = 2;
      break;
  }
  for (const auto& [kind, path] : outcome.result.artifacts)
    out << to_string(kind) << ": " << path.string() << '\n';
  if (outcome.report) out << "report: " << outcome.report->string() << '\n';
  out << "database: " << store.path().string() << " (hilt show " << outcome.run << ")\n";
  events.run_finished(outcome);
  out.flush();

  // 7. The fleet, once everything is recorded and printed: the run never waits for the network.
  sync_after_run(store,
                 fleet::resolve_fleet_target(request.fleet_url, station.fleet_url, station.source),
                 outcome.run, std::cerr);
  return outcome;
}

}  // namespace hilt::harness::run
