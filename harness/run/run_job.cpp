#include "harness/run/run_job.hpp"

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "core/version.hpp"
#include "harness/run/analysis.hpp"
#include "harness/run/db_recorder.hpp"
#include "harness/run/fleet_after_run.hpp"
#include "harness/run/hardware_rig.hpp"
#include "harness/run/sim_rig.hpp"
#include "harness/run/station_turntable.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"
#include "procedures/loader.hpp"

namespace hilt::run {

namespace {

bool is_simulated(const station::Station& station) {
  return station.turntable.kind == station::TurntableKind::kSimulated || station.unit_link == "sim";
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
    if (!reply.cannot_ask.empty()) throw procedures::AbortError(reply.cannot_ask);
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

namespace {

// The in-process simulated rig, or Modbus + serial/TCP links (opening the unit's link may fail:
// nothing is recorded yet).
std::unique_ptr<procedures::Rig> make_rig(const RunRequest& request,
                                          const station::Station& station) {
  if (!is_simulated(station)) return HardwareRig::from_station(station);
  sim::SimOptions sim = request.sim;
  sim.site = station.site;
  return std::make_unique<SimRig>(sim, station.limits, request.sim_time_scale);
}

std::string unit_serial(const RunRequest& request, const station::Station& station) {
  if (request.unit_serial && !request.unit_serial->empty()) return *request.unit_serial;
  return is_simulated(station) ? "SIM-" + std::to_string(request.sim.seed) : "UNKNOWN";
}

// The run's row and its start event (who, from where), before the first motion.
db::RunId begin_run(db::ResultsStore& store, const RunRequest& request,
                    const station::Station& station, const procedures::Procedure& procedure,
                    const std::string& serial, const std::string& start_detail) {
  db::RunStart start;
  start.station = store.upsert_station({station.id, station.description, station.sha256});
  start.unit = store.upsert_unit({serial, request.unit_model});
  start.procedure =
      store.upsert_procedure({procedure.name, procedure.version, procedure.sha256, procedure.text});
  start.operator_name = request.operator_name;
  start.software_version = kVersion;
  start.git_hash = kGitHash;
  const db::RunId run = store.begin_run(start);
  store.add_run_event(run, {"start", start.operator_name, request.client, start_detail});
  return run;
}

// The face's run_started: the steps to come, who and what.
void announce(RunEvents& events, const RunRequest& request, const station::Station& station,
              const procedures::Procedure& procedure, const std::string& serial, db::RunId run) {
  RunStarted started{run,    procedure.name,        procedure.version, {},
                     serial, request.operator_name, station.id};
  for (const procedures::Step& step : procedure.steps) started.steps.push_back(step.name);
  events.run_started(started);
}

procedures::RunResult run_recorded(const RunRequest& request, const station::Station& station,
                                   const procedures::Procedure& procedure, procedures::Rig& rig,
                                   db::ResultsStore& store, const RunOutcome& outcome,
                                   RunEvents& events, const std::atomic<int>& stop_signal,
                                   estimation::AnalysedCaptures& analysed) {
  OperatorHooks hooks(events, store, outcome.run);
  procedures::EngineOptions options;
  options.site = station.site;
  options.capture_dir = outcome.run_dir;
  options.analyser = estimation_analyser(&analysed);
  // A prompt on a hardware station must not be assumed done (mounting the unit, say): unless told
  // to skip them, it goes to the face even when the face cannot ask (it then refuses, and the run
  // stops). On the simulated rig there is nothing to do by hand.
  if (events.interactive() || (!is_simulated(station) && !request.skip_prompts))
    options.prompt = [&](const std::string& message) { return hooks.prompt(message); };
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
                                                  estimation::AnalysedCaptures& analysed,
                                                  RunEvents& events) {
  if (!request.report_writer) return std::nullopt;
  try {
    return request.report_writer(store, outcome.run, outcome.run_dir, analysed);
  } catch (const std::exception& e) {
    events.log(std::string("the report could not be written: ") + e.what());
    return std::nullopt;
  }
}

// The run's row, recorded before the first motion, and the outcome that names it.
RunOutcome begin_outcome(const RunRequest& request, const station::Station& station,
                         const procedures::Procedure& procedure, db::ResultsStore& store,
                         procedures::Rig& rig, RunEvents& events) {
  RunOutcome outcome;
  outcome.procedure = procedure.name;
  outcome.procedure_version = procedure.version;
  outcome.unit_serial = unit_serial(request, station);
  outcome.station = station.id;
  outcome.db_path = store.path();
  // The controller's own identity (ACL *IDN?) with the run's start: which table ran it.
  const std::string table_identity = station::is_acl(station.turntable.kind)
                                         ? "turntable " + rig.turntable().identify().description
                                         : "";
  outcome.run = begin_run(store, request, station, procedure, outcome.unit_serial, table_identity);
  outcome.run_dir = run_directory(store.path(), outcome.run);
  events.log("run " + std::to_string(outcome.run) + ": " + procedure.name + " " +
             procedure.version + " (" + procedure.source + ", sha256 " +
             procedure.sha256.substr(0, 12) + ") on station " + station.id + ", unit " +
             outcome.unit_serial + ", database " + store.path().string());
  return outcome;
}

}  // namespace

RunOutcome run_job(const RunRequest& request, RunEvents& events) {
  // Ctrl-C / SIGTERM from the first moment: during the set-up below it cancels the run before
  // anything is recorded or moves; later the engine sees it at its next poll and stops the rig.
  // (Installed here, not at the first step: a shell's background job inherits SIGINT ignored,
  // and a signal that came while it still was would have been lost.)
  // A caller with its own handler (the panel's server) passes its flag instead.
  std::optional<ScopedStopSignals> own_signals;
  if (!request.stop_signal) own_signals.emplace();
  const std::atomic<int>& stop_signal =
      request.stop_signal ? *request.stop_signal : own_signals->received();

  // 1. Everything validated before anything moves or is recorded.
  const station::Station station = request.station_file
                                       ? station::load_station(*request.station_file)
                                       : station::default_sim_station();
  const procedures::Procedure procedure =
      procedures::resolve_procedure(request.procedure, station.limits);
  // Nothing else on this host may drive the station's table or unit while the run holds it
  // (refused at once, naming the holder); the lock dies with the process.
  station::StationLock lock = station::StationLock::take(station::station_resources(station));

  // 2. The database (runs left running by a dead process become interrupted here).
  db::ResultsStore store = db::ResultsStore::open(request.db_path);
  for (db::RunId id : store.open_report().interrupted_runs)
    events.log("run " + std::to_string(id) +
               " was left running by a process that is gone: marked interrupted");

  // 3. The rig, 4. the run row before the first motion.
  const std::unique_ptr<procedures::Rig> rig = make_rig(request, station);
  check_controller_limits(rig->turntable(), station, request.procedure);
  if (const int sig = stop_signal.load(); sig != 0)
    throw Interrupted(interrupted_by(sig) +
                      " before the run started: nothing recorded, nothing moved");
  RunOutcome outcome = begin_outcome(request, station, procedure, store, *rig, events);
  lock.set_run(outcome.run);

  // 5. The procedure, 6. report and verdict.
  announce(events, request, station, procedure, outcome.unit_serial, outcome.run);
  // The estimate steps' analyses, kept for the report (which then reads no capture again).
  estimation::AnalysedCaptures analysed;
  outcome.result = run_recorded(request, station, procedure, *rig, store, outcome, events,
                                stop_signal, analysed);
  store.finish_run(outcome.run, outcome.result.status, outcome.result.reason);
  outcome.report = write_report(request, store, outcome, analysed, events);
  events.run_finished(outcome);

  // 7. The fleet, once everything is recorded and the face has the verdict: the run never waits
  // for the network.
  const std::optional<fleet::FleetTarget> fleet =
      request.fleet ? request.fleet
                    : fleet::station_fleet_target(station.fleet_url, station.source);
  if (const std::optional<std::string> line = sync_after_run(store, fleet, outcome.run))
    events.log(*line);
  return outcome;
}

}  // namespace hilt::run
