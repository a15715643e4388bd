#pragma once
// The run engine's one entry: validates the station and the procedure before anything moves (a
// bad file is an InputError, nothing recorded), records the run in the results database before the
// first motion, runs the procedure on the station's rig (the in-process simulated rig, or Modbus +
// serial/TCP links), finishes the run with its verdict or abort reason, writes the report and
// returns the outcome. It talks to no terminal: progress, log lines and the finished run go to the
// face's RunEvents (harness/cli renders them on a terminal and chooses the exit code, the panel on
// its page), and it reads no environment: the face resolves its defaults ($USER, $HILT_DB, ...).
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/fleet/fleet_target.hpp"
#include "db/results_store.hpp"
#include "estimation/analysis.hpp"
#include "harness/run/run_events.hpp"
#include "procedures/engine.hpp"
#include "sim/sim_options.hpp"

namespace hilt::run {

// Writes the HTML report of a finished run into out_dir; returns its path. `analysed` holds the
// run's own analyses of its captures (the writer may take them instead of reading the files).
using ReportWriter = std::function<std::filesystem::path(db::ResultsStore& store, db::RunId run,
                                                         const std::filesystem::path& out_dir,
                                                         estimation::AnalysedCaptures& analysed)>;

// Writes the page of a finished batch into out_dir; returns its path.
using BatchReportWriter = std::function<std::filesystem::path(
    const db::ResultsStore& store, const std::string& batch_uuid,
    const std::filesystem::path& out_dir)>;

struct RunRequest {
  std::string procedure = "acceptance";               // a file, or a built-in name
  std::optional<std::filesystem::path> station_file;  // none: the built-in simulated rig
  std::optional<std::string> unit_serial;             // none: "SIM-<seed>" on the simulated rig
  // A batch (docs/batch.md): the serial numbers in the station's socket order, "-" for a socket
  // left empty; one per socket. Empty: unit_serial, for a station of one socket.
  std::vector<std::string> unit_serials;
  // The built-in simulated station with this many sockets (A, B, ...); 0: the station's own.
  int sim_units = 0;
  std::string unit_model = "reference dual-axis RINS (ICD RINS-SER-1)";
  std::string operator_name = "unknown";  // recorded with the run
  std::filesystem::path db_path = "hilt.db";
  // The fleet server to upload to after the run, as the face chose it (a flag, a variable); none:
  // the station file's, if it names one.
  std::optional<fleet::FleetTarget> fleet;
  // The simulated rig's unit (its site is the station's); socket k's unit has seed sim.seed + k.
  sim::SimOptions sim;
  // One simulated unit per socket, as given (seeds included), instead of `sim` for all.
  std::vector<sim::SimOptions> sim_sockets;
  double sim_time_scale = 0.0;  // > 0: the simulated rig paced at this many times real time
  // Skip the procedure's operator prompts. Otherwise, on a hardware station, every prompt goes to
  // the face (which may refuse it when it cannot ask); on the simulated rig only to an
  // interactive face (there is nothing to do by hand).
  bool skip_prompts = false;
  ReportWriter report_writer;             // empty: no report
  BatchReportWriter batch_report_writer;  // a batch's page linking its runs' reports; empty: none
  std::string client = "terminal";        // where the operator started the run from (recorded)
  // Set by the caller's signal handler; none: run_job catches SIGINT and SIGTERM itself.
  const std::atomic<int>* stop_signal = nullptr;
};

struct RunOutcome {
  db::RunId run = 0;
  procedures::RunResult result;  // status, reason, steps and their judged measurements, artifacts
  std::string procedure;         // name
  std::string procedure_version;
  std::string unit_serial;
  std::string station;  // id
  std::optional<std::filesystem::path> report;
  std::filesystem::path run_dir;
  std::filesystem::path db_path;  // the database the run is recorded in
  std::string batch_uuid;         // the batch the run belongs to; empty: a run on its own
  std::string socket;             // its unit's socket in the batch ("A" for a run on its own)
};

// The runs of one table session (docs/batch.md), in socket order, the empty sockets left out.
struct BatchOutcome {
  std::string batch_uuid;  // empty: one run on its own
  std::vector<RunOutcome> runs;
  std::optional<std::filesystem::path> report;  // the batch's page, beside its runs' folders
  // The worst of the runs' statuses, in the order error, interrupted, aborted, failed, passed:
  // what the batch's exit code says.
  RunStatus status() const;
};

// Which run a face is for: its socket, its unit, and how many runs the batch has (1: a run on its
// own).
struct SocketFace {
  std::string socket;
  std::string unit_serial;
  std::size_t runs = 1;
};
// Each socket's face: the run of that socket tells it what happens, from that run's thread.
using SocketEvents = std::function<RunEvents&(const SocketFace& face)>;

// Runs the job, telling `events` (the face) what happens. Throws hilt::Error (InputError for a bad
// station or procedure) when the run cannot start; once it is recorded, it returns its outcome.
RunOutcome run_job(const RunRequest& request, RunEvents& events);

// Runs the job on every socket of the station that has a unit: one run each, recorded with the
// batch's UUID and the socket when there are several. The table steps run once for all (the runs
// meet before each); the units' steps run concurrently, each on its own link and thread. A unit's
// lost link, restart or silence ends its own run; a table fault, an operator's abort or a signal
// ends them all, and the table stops. Throws as run_job before anything is recorded (a bad
// station, procedure or serial list; a socket whose link cannot be opened).
BatchOutcome run_batch(const RunRequest& request, const SocketEvents& events);

}  // namespace hilt::run
