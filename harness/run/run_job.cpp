#include "harness/run/run_job.hpp"

#include <algorithm>
#include <array>
#include <exception>
#include <thread>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "core/version.hpp"
#include "db/uuid.hpp"
#include "harness/run/analysis.hpp"
#include "harness/run/batch_rigs.hpp"
#include "harness/run/db_recorder.hpp"
#include "harness/run/fleet_after_run.hpp"
#include "harness/run/prompts_once.hpp"
#include "harness/run/station_turntable.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"
#include "procedures/loader.hpp"

namespace hilt::run {

namespace {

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
  OperatorHooks(RunEvents& events, db::ResultsStore& store, db::RunId run, PromptsOnce* batch)
      : events_(events), store_(store), run_(run), batch_(batch) {}

  procedures::PromptAnswer prompt(const std::string& message) {
    const PromptReply reply = batch_ ? batch_->ask(message, [&] { return events_.prompt(message); })
                                     : events_.prompt(message);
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
  PromptsOnce* batch_;  // a batch's prompts, asked once for all its runs; none: this run's own
  bool aborted_ = false;
};

}  // namespace

namespace {

// The run's row and its start event (who, from where), before the first motion.
db::RunId begin_run(db::ResultsStore& store, const RunRequest& request,
                    const station::Station& station, const procedures::Procedure& procedure,
                    const RunOutcome& outcome, const std::string& start_detail) {
  db::RunStart start;
  start.batch_uuid = outcome.batch_uuid;
  if (!outcome.batch_uuid.empty()) start.socket = outcome.socket;
  start.station = store.upsert_station({station.id, station.description, station.sha256});
  start.unit = store.upsert_unit({outcome.unit_serial, request.unit_model});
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

// What the runs of one batch share while they run: the table barrier and the operator's prompts
// (asked once for all: the first run to reach one asks, the others take its answer).
struct BatchShared {
  explicit BatchShared(int runs) : barrier(runs) {}
  procedures::TableBarrier barrier;
  PromptsOnce prompts;
};

procedures::RunResult run_recorded(const RunRequest& request, const station::Station& station,
                                   const procedures::Procedure& procedure, procedures::Rig& rig,
                                   db::ResultsStore& store, const RunOutcome& outcome,
                                   RunEvents& events, const std::atomic<int>& stop_signal,
                                   estimation::AnalysedCaptures& analysed,
                                   const station::Socket& socket, BatchShared* batch, int index) {
  OperatorHooks hooks(events, store, outcome.run, batch ? &batch->prompts : nullptr);
  procedures::EngineOptions options;
  options.mounting = socket.mounting;
  if (batch) {
    options.table_barrier = &batch->barrier;
    options.batch_index = index;
  }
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
                         const SocketRig& unit, const std::string& batch_uuid, RunEvents& events) {
  procedures::Rig& rig = *unit.rig;
  RunOutcome outcome;
  outcome.procedure = procedure.name;
  outcome.procedure_version = procedure.version;
  outcome.unit_serial = unit.serial;
  outcome.station = station.id;
  outcome.batch_uuid = batch_uuid;
  outcome.socket = unit.socket.name;
  outcome.db_path = store.path();
  // The controller's own identity (ACL *IDN?) with the run's start: which table ran it.
  const std::string table_identity = station::is_acl(station.turntable.kind)
                                         ? "turntable " + rig.turntable().identify().description
                                         : "";
  outcome.run = begin_run(store, request, station, procedure, outcome, table_identity);
  outcome.run_dir = run_directory(store.path(), outcome.run);
  events.log(
      "run " + std::to_string(outcome.run) + ": " + procedure.name + " " + procedure.version +
      " (" + procedure.source + ", sha256 " + procedure.sha256.substr(0, 12) + ") on station " +
      station.id + ", unit " + outcome.unit_serial +
      (batch_uuid.empty() ? "" : " in socket " + outcome.socket + " of batch " + batch_uuid) +
      ", database " + store.path().string());
  return outcome;
}

// One socket's run once recorded: its own database connection, rig, face and outcome.
struct SocketJob {
  SocketRig* unit = nullptr;
  RunEvents* events = nullptr;
  std::optional<db::ResultsStore> store;
  RunOutcome outcome;
  std::exception_ptr failure;  // what escaped the run (a database error), rethrown after all end
};

// The procedure, the verdict and the report of one socket's run (on its own thread in a batch).
void run_socket(const RunRequest& request, const station::Station& station,
                const procedures::Procedure& procedure, const std::atomic<int>& stop_signal,
                BatchShared* batch, int index, SocketJob& job) noexcept {
  try {
    RunEvents& events = *job.events;
    db::ResultsStore& store = *job.store;
    announce(events, request, station, procedure, job.outcome.unit_serial, job.outcome.run);
    // The estimate steps' analyses, kept for the report (which then reads no capture again).
    estimation::AnalysedCaptures analysed;
    job.outcome.result =
        run_recorded(request, station, procedure, *job.unit->rig, store, job.outcome, events,
                     stop_signal, analysed, job.unit->socket, batch, index);
    store.finish_run(job.outcome.run, job.outcome.result.status, job.outcome.result.reason);
    job.outcome.report = write_report(request, store, job.outcome, analysed, events);
    events.run_finished(job.outcome);
  } catch (...) {
    job.failure = std::current_exception();
    if (batch) batch->barrier.leave(index);
  }
}

}  // namespace

RunOutcome run_job(const RunRequest& request, RunEvents& events) {
  BatchOutcome batch = run_batch(request, [&](const SocketFace&) -> RunEvents& { return events; });
  return std::move(batch.runs.at(0));
}

RunStatus BatchOutcome::status() const {
  // Worst first, as the exit code ranks them.
  constexpr std::array<RunStatus, 5> kWorstFirst = {RunStatus::kError, RunStatus::kInterrupted,
                                                    RunStatus::kAborted, RunStatus::kFailed,
                                                    RunStatus::kPassed};
  for (RunStatus s : kWorstFirst)
    if (std::ranges::any_of(runs, [&](const RunOutcome& r) { return r.result.status == s; }))
      return s;
  return RunStatus::kPassed;
}

BatchOutcome run_batch(const RunRequest& request, const SocketEvents& events_for) {
  // Ctrl-C / SIGTERM from the first moment: during the set-up below it cancels the run before
  // anything is recorded or moves; later the engines see it at their next poll and stop the rig.
  // (Installed here, not at the first step: a shell's background job inherits SIGINT ignored,
  // and a signal that came while it still was would have been lost.)
  // A caller with its own handler (the panel's server) passes its flag instead.
  std::optional<ScopedStopSignals> own_signals;
  if (!request.stop_signal) own_signals.emplace();
  const std::atomic<int>& stop_signal =
      request.stop_signal ? *request.stop_signal : own_signals->received();

  // 1. Everything validated before anything moves or is recorded.
  const station::Station station = request_station(request);
  const procedures::Procedure procedure =
      procedures::resolve_procedure(request.procedure, station.limits);
  // Nothing else on this host may drive the station's table or units while the run holds them
  // (refused at once, naming the holder); the lock dies with the process.
  station::StationLock lock = station::StationLock::take(station::station_resources(station));

  // 2. The database (runs left running by a dead process become interrupted here).
  db::ResultsStore store = db::ResultsStore::open(request.db_path);

  // 3. The rigs (every link opened), 4. the runs' rows before the first motion.
  BatchRigs rigs = make_rigs(request, station);
  const auto face_of = [&](const SocketRig& unit) -> RunEvents& {
    return events_for({unit.socket.name, unit.serial, rigs.sockets.size()});
  };
  RunEvents& first_events = face_of(rigs.sockets.front());
  for (db::RunId id : store.open_report().interrupted_runs)
    first_events.log("run " + std::to_string(id) +
                     " was left running by a process that is gone: marked interrupted");
  check_controller_limits(rigs.sockets.front().rig->turntable(), station, request.procedure);
  if (const int sig = stop_signal.load(); sig != 0)
    throw Interrupted(interrupted_by(sig) +
                      " before the run started: nothing recorded, nothing moved");
  BatchOutcome batch;
  if (rigs.sockets.size() > 1) batch.batch_uuid = db::uuid_v7();
  std::vector<SocketJob> jobs(rigs.sockets.size());
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    SocketJob& job = jobs[k];
    job.unit = &rigs.sockets[k];
    job.events = &face_of(*job.unit);
    job.store.emplace(k == 0 ? std::move(store) : db::ResultsStore::open(request.db_path));
    job.outcome = begin_outcome(request, station, procedure, *job.store, *job.unit,
                                batch.batch_uuid, *job.events);
  }
  lock.set_run(jobs.front().outcome.run);

  // 5. The procedure, 6. reports and verdicts: one socket on this thread, a batch on one thread
  // per socket.
  if (jobs.size() == 1) {
    run_socket(request, station, procedure, stop_signal, nullptr, 0, jobs.front());
  } else {
    BatchShared shared(static_cast<int>(jobs.size()));
    std::vector<std::jthread> threads;
    for (std::size_t k = 0; k < jobs.size(); ++k)
      threads.emplace_back([&, k] {
        run_socket(request, station, procedure, stop_signal, &shared, static_cast<int>(k), jobs[k]);
      });
  }
  for (SocketJob& job : jobs)
    if (job.failure) std::rethrow_exception(job.failure);
  if (!batch.batch_uuid.empty() && request.batch_report_writer) {
    try {
      batch.report = request.batch_report_writer(*jobs.front().store, batch.batch_uuid,
                                                 jobs.front().outcome.run_dir.parent_path());
    } catch (const std::exception& e) {
      first_events.log(std::string("the batch report could not be written: ") + e.what());
    }
  }

  // 7. The fleet, once everything is recorded and the faces have the verdicts: the runs never
  // wait for the network.
  const std::optional<fleet::FleetTarget> fleet =
      request.fleet ? request.fleet
                    : fleet::station_fleet_target(station.fleet_url, station.source);
  for (SocketJob& job : jobs) {
    if (const std::optional<std::string> line = sync_after_run(*job.store, fleet, job.outcome.run))
      job.events->log(*line);
    batch.runs.push_back(std::move(job.outcome));
  }
  return batch;
}

}  // namespace hilt::run
