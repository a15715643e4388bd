#pragma once
// `hilt run`: the main job. Validates the station and the procedure before anything moves (a bad
// file is an InputError: exit 2, nothing recorded), records the run in the results database before
// the first motion, runs the procedure on the station's rig (the in-process simulated rig, or
// Modbus + serial/TCP links), finishes the run with its verdict or abort reason, writes the report
// and prints the verdict table.
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include "db/results_store.hpp"
#include "estimation/analysis.hpp"
#include "harness/run/run_events.hpp"
#include "procedures/engine.hpp"
#include "sim/sim_options.hpp"

namespace hilt::harness::run {

// Writes the HTML report of a finished run into out_dir; returns its path. `analysed` holds the
// run's own analyses of its captures (the writer may take them instead of reading the files).
using ReportWriter = std::function<std::filesystem::path(db::ResultsStore& store, db::RunId run,
                                                         const std::filesystem::path& out_dir,
                                                         estimation::AnalysedCaptures& analysed)>;

struct RunRequest {
  std::string procedure = "acceptance";               // a file, or a built-in name
  std::optional<std::filesystem::path> station_file;  // none: the built-in simulated rig
  std::optional<std::string> unit_serial;             // none: "SIM-<seed>" on the simulated rig
  std::string unit_model = "reference dual-axis RINS (ICD RINS-SER-1)";
  std::optional<std::string> operator_name;  // none: $USER
  std::optional<std::string> db_path;        // none: $HILT_DB, else ./hilt.db
  // The fleet server to upload to after the run; none: $HILT_FLEET_URL, else the station file's.
  std::optional<std::string> fleet_url;
  sim::SimOptions sim;          // the simulated rig's unit (its site is the station's)
  double sim_time_scale = 0.0;  // > 0: the simulated rig paced at this many times real time
  bool interactive = false;     // ask the procedure's prompts on the terminal
  // --yes: skip the prompts when not interactive. Without it a prompt that cannot be asked stops
  // a run on a hardware station (the simulated rig skips them anyway).
  bool skip_prompts = false;
  bool terminal_progress = false;  // a live progress line (stderr is a terminal)
  ReportWriter report_writer;      // empty: no report
  // The face the run reports to and asks (the panel); none: the terminal (progress on stderr,
  // prompts on stdin when `interactive`).
  RunEvents* events = nullptr;
  std::string client = "terminal";  // where the operator started the run from (recorded)
  // Set by the caller's signal handler; none: run_job catches SIGINT and SIGTERM itself.
  const std::atomic<int>* stop_signal = nullptr;
};

struct RunOutcome {
  db::RunId run = 0;
  procedures::RunResult result;
  std::optional<std::filesystem::path> report;
  std::filesystem::path run_dir;
  int exit_code = 2;
};

// Runs the job; the verdict table goes to `out`, progress and logs to stderr.
RunOutcome run_job(const RunRequest& request, std::ostream& out);

// The verdict table of a run: every measurement with a limit, its value, limit and verdict.
void print_verdict_table(const procedures::RunResult& result, std::ostream& out);

}  // namespace hilt::harness::run
