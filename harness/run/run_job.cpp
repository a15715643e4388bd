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
#include "harness/run/sim_rig.hpp"
#include "harness/run/station_turntable.hpp"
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

namespace {

// The in-process simulated rig, or Modbus + serial/TCP links (opening the unit's link may fail:
// nothing is recorded yet).
std::unique_ptr<procedures::Rig> make_rig(const RunRequest& request, const Station& station) {
  if (!is_simulated(station)) return HardwareRig::from_station(station);
  sim::SimOptions sim = request.sim;
  sim.site = station.site;
  return std::make_unique<SimRig>(sim, station.limits, request.sim_time_scale);
}

std::string unit_serial(const RunRequest& request, const Station& station) {
  if (request.unit_serial && !request.unit_serial->empty()) return *request.unit_serial;
  return is_simulated(station) ? "SIM-" + std::to_string(request.sim.seed) : "UNKNOWN";
}

std::string operator_name(const RunRequest& request) {
  const char* user = std::getenv("USER");
  return request.operator_name.value_or(user ? user : "unknown");
}

// The run's row and its start event (who, from where), before the first motion.
db::RunId begin_run(db::ResultsStore& store, const RunRequest& request, const Station& station,
                    const procedures::Procedure& procedure, const std::string& serial,
                    const std::string& start_detail) {
  db::RunStart start;
  start.station = store.upsert_station({station.id, station.description, station.sha256});
  start.unit = store.upsert_unit({serial, request.unit_model});
  start.procedure =
      store.upsert_procedure({procedure.name, procedure.version, procedure.sha256, procedure.text});
  start.operator_name = operator_name(request);
  start.software_version = kVersion;
  start.git_hash = kGitHash;
  const db::RunId run = store.begin_run(start);
  store.add_run_event(run, {"start", start.operator_name, request.client, start_detail});
  return run;
}

// The face's run_started: the steps to come, who and what.
void announce(RunEvents& events, const RunRequest& request, const Station& station,
              const procedures::Procedure& procedure, const std::string& serial, db::RunId run) {
  RunStarted started{run,    procedure.name,         procedure.version, {},
                     serial, operator_name(request), station.id};
  for (const procedures::Step& step : procedure.steps) started.steps.push_back(step.name);
  events.run_started(started);
}

// A prompt nobody can answer: on a hardware station it stops the run (an operator step, such as
// mounting the unit, must not be assumed done) unless --yes said to skip prompts; on the
// simulated rig there is nothing to do by hand and prompts are skipped.
procedures::PromptAnswer refuse_unaskable_prompt(const std::string& message) {
  throw procedures::AbortError("the operator prompt \"" + message +
                               "\" cannot be asked (stdin is not a terminal) on a hardware "
                               "station: answer it at a terminal, or give --yes to skip prompts");
}

procedures::RunResult run_recorded(const RunRequest& request, const Station& station,
                                   const procedures::Procedure& procedure, procedures::Rig& rig,
                                   db::ResultsStore& store, const RunOutcome& outcome,
                                   RunEvents& events, const std::atomic<int>& stop_signal,
                                   estimation::AnalysedCaptures& analysed) {
  OperatorHooks hooks(events, store, outcome.run);
  procedures::EngineOptions options;
  options.site = station.site;
  options.capture_dir = outcome.run_dir;
  options.analyser = estimation_analyser(&analysed);
  if (events.interactive())
    options.prompt = [&](const std::string& message) { return hooks.prompt(message); };
  else if (!is_simulated(station) && !request.skip_prompts)
    options.prompt = refuse_unaskable_prompt;
  options.abort_request = [&] { return hooks.abort_request(); };
  options.stop_signal = &stop_signal;
  DbRecorder recorder(store, outcome.run);
  try {
    return procedures::run_procedure(procedure, rig, recorder, events, options);
  } catch (const std::exception& e) {
    // The recorder itself failed (the rig is already safe): record what we can.
    procedures::RunResult result;
    result.status = RunStatus::kError;
    result.reason = e.what();
    return result;
  }
}

// The writer records the report as the run's `report` artifact; a failure is logged, not fatal.
std::optional<std::filesystem::path> write_report(const RunRequest& request,
                                                  db::ResultsStore& store,
                                                  const RunOutcome& outcome,
                                                  estimation::AnalysedCaptures& analysed) {
  if (!request.report_writer) return std::nullopt;
  try {
    return request.report_writer(store, outcome.run, outcome.run_dir, analysed);
  } catch (const std::exception& e) {
    std::cerr << "hilt run: the report could not be written: " << e.what() << '\n';
    return std::nullopt;
  }
}

// 0 pass, 1 fail, 2 abort or error; the verdict line says which and why.
int print_verdict_line(const procedures::RunResult& result, std::ostream& out) {
  switch (result.status) {
    case RunStatus::kPassed:
      out << "PASS\n";
      return 0;
    case RunStatus::kFailed:
      out << "FAIL: " << result.reason << '\n';
      return 1;
    case RunStatus::kAborted:
      out << "ABORTED: " << result.reason << '\n';
      return 2;
    case RunStatus::kError:
    case RunStatus::kRunning:  // the engine never ends a run running or interrupted
    case RunStatus::kInterrupted:
      break;
  }
  out << "ERROR: " << result.reason << '\n';
  return 2;
}

void print_paths(const RunOutcome& outcome, const db::ResultsStore& store, std::ostream& out) {
  for (const auto& [kind, path] : outcome.result.artifacts)
    out << to_string(kind) << ": " << path.string() << '\n';
  if (outcome.report) out << "report: " << outcome.report->string() << '\n';
  out << "database: " << store.path().string() << " (hilt show " << outcome.run << ")\n";
}

}  // namespace

RunOutcome run_job(const RunRequest& request, std::ostream& out) {
  // Ctrl-C / SIGTERM from the first moment: during the set-up below it cancels the run before
  // anything is recorded or moves; later the engine sees it at its next poll and stops the rig.
  // (Installed here, not at the first step: a shell's background job inherits SIGINT ignored,
  // and a signal that came while it still was would have been lost.)
  // A caller with its own handler (the panel's server) passes its flag instead.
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

  // 3. The rig, 4. the run row before the first motion.
  const std::unique_ptr<procedures::Rig> rig = make_rig(request, station);
  check_controller_limits(rig->turntable(), station, request.procedure);
  if (const int sig = stop_signal.load(); sig != 0)
    throw Interrupted(interrupted_by(sig) +
                      " before the run started: nothing recorded, nothing moved");
  const std::string serial = unit_serial(request, station);
  RunOutcome outcome;
  // The controller's own identity (ACL *IDN?) with the run's start: which table ran it.
  const std::string table_identity =
      is_acl(station.turntable.kind) ? "turntable " + rig->turntable().identify().description : "";
  outcome.run = begin_run(store, request, station, procedure, serial, table_identity);
  outcome.run_dir = run_directory(store.path(), outcome.run);
  std::cerr << "hilt run: run " << outcome.run << ": " << procedure.name << " " << procedure.version
            << " (" << procedure.source << ", sha256 " << procedure.sha256.substr(0, 12)
            << ") on station " << station.id << ", unit " << serial << ", database "
            << store.path().string() << '\n';

  // 5. The procedure, 6. report and verdict.
  announce(events, request, station, procedure, serial, outcome.run);
  // The estimate steps' analyses, kept for the report (which then reads no capture again).
  estimation::AnalysedCaptures analysed;
  outcome.result = run_recorded(request, station, procedure, *rig, store, outcome, events,
                                stop_signal, analysed);
  store.finish_run(outcome.run, outcome.result.status, outcome.result.reason);
  outcome.report = write_report(request, store, outcome, analysed);
  out << "run " << outcome.run << ": " << procedure.name << " " << procedure.version << ", unit "
      << serial << ", station " << station.id << "\n\n";
  print_verdict_table(outcome.result, out);
  out << '\n';
  outcome.exit_code = print_verdict_line(outcome.result, out);
  print_paths(outcome, store, out);
  events.run_finished(outcome);
  out.flush();

  // 7. The fleet, once everything is recorded and printed: the run never waits for the network.
  sync_after_run(store,
                 fleet::resolve_fleet_target(request.fleet_url, station.fleet_url, station.source),
                 outcome.run, std::cerr);
  return outcome;
}

}  // namespace hilt::harness::run
