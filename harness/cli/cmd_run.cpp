// hilt run [PROCEDURE] [--station FILE] [--unit SN]... [--operator NAME] [--db FILE] [--sim-...]:
// the main job, for one unit or a batch of them (one --unit per socket). Exit 0 pass (every unit),
// 1 fail, 2 error or abort (the worst of the batch).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <vector>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/sim_options.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/cli/terminal/progress_display.hpp"
#include "harness/cli/terminal/run_output.hpp"
#include "harness/report/batch_report.hpp"
#include "harness/report/junit.hpp"
#include "harness/report/report.hpp"
#include "harness/run/run_job.hpp"

namespace hilt::cli {
namespace {

// --junit FILE is opened before anything moves (a path that cannot be written is bad input, not a
// lost result) and filled from the run's record once it ends.
std::ofstream open_junit(const std::string& path) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw InputError("--junit " + path + ": cannot write: " + std::strerror(errno));
  return out;
}

// Every run of the batch (one testsuite each).
void write_run_junit(std::ofstream& out, const std::string& path, const run::BatchOutcome& batch) {
  const db::ResultsStore store = db::open_existing(batch.runs.front().db_path);
  std::vector<db::RunRecord> runs;
  for (const run::RunOutcome& r : batch.runs) runs.push_back(store.run(r.run));
  report::write_junit(out, runs);
  out.flush();
  if (!out) throw Error("--junit " + path + ": writing failed");
}

// The terminal's faces of a run or a batch: one display for a run on its own (the live line on a
// terminal); for a batch one per socket, its lines labelled with the socket and the unit, its
// verdict table kept until every run has ended.
class TerminalFaces {
 public:
  explicit TerminalFaces(bool interactive) : interactive_(interactive) {}

  run::RunEvents& face(const run::SocketFace& which) {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto it = faces_.find(which.socket);
    if (it != faces_.end()) return *it->second.display;
    Face& f = faces_[which.socket];
    if (which.runs == 1)
      f.display = std::make_unique<terminal::ProgressDisplay>(
          stderr, std::cout, ::isatty(STDERR_FILENO) != 0, interactive_);
    else
      f.display = std::make_unique<terminal::ProgressDisplay>(
          stderr, f.verdict, false, interactive_, 10.0,
          "hilt run [" + which.socket + " " + which.unit_serial + "]");
    return *f.display;
  }

  // A batch's verdict tables in socket order, then its table.
  void print(const run::BatchOutcome& batch) {
    if (batch.runs.size() < 2) return;
    for (const run::RunOutcome& r : batch.runs)
      std::cout << "socket " << r.socket << ": " << faces_[r.socket].verdict.str() << '\n';
    terminal::print_batch_outcome(batch, std::cout);
    if (batch.report) std::cout << "batch report: " << batch.report->string() << '\n';
  }

 private:
  struct Face {
    std::ostringstream verdict;
    std::unique_ptr<terminal::ProgressDisplay> display;
  };
  bool interactive_;
  std::mutex mutex_;
  std::map<std::string, Face> faces_;
};

Action setup(CLI::App& sub) {
  auto request = std::make_shared<run::RunRequest>();
  auto units = std::make_shared<std::vector<std::string>>();
  auto sim = std::make_shared<SimOptionLists>();
  auto operator_name = std::make_shared<std::string>();
  auto db = std::make_shared<std::string>();
  auto station = std::make_shared<std::string>();
  auto yes = std::make_shared<bool>(false);
  auto junit = std::make_shared<std::string>();

  sub.add_option("procedure", request->procedure,
                 "procedure file, or a built-in: acceptance (default), characterisation, "
                 "ci-acceptance");
  sub.add_option("--station", *station,
                 "station file (turntable, unit link, site, limits); default: the built-in "
                 "in-process simulated rig");
  sub.add_option("--unit", *units,
                 "serial number of the unit under test (default on the simulated rig: "
                 "SIM-<seed>); on a station of several sockets one --unit per socket, in order, "
                 "'-' for an empty one");
  sub.add_option("--sim-units", request->sim_units,
                 "simulated rig: this many units on the table, sockets A, B, ... (one run each, "
                 "one batch)")
      ->check(CLI::Range(1, 16));
  sub.add_option("--operator", *operator_name,
                 "operator name recorded with the run (default $USER)");
  sub.add_option("--db", *db, terminal::kDbOptionHelp);
  auto fleet_url = std::make_shared<std::string>();
  sub.add_option("--fleet-url", *fleet_url,
                 "upload to this central PostgreSQL after the run (default $HILT_FLEET_URL, else "
                 "the station file's fleet url)");
  sub.add_flag("--yes,--non-interactive", *yes,
               "do not ask the procedure's operator prompts (skipped; also when stdin is not a "
               "terminal)");
  sub.add_option("--junit", *junit,
                 "also write the run as JUnit XML to this file (one testsuite, a testcase per "
                 "measurement)");
  add_sim_options(sub, *sim, request->sim_time_scale);

  return [=]() {
    run::RunRequest r = *request;
    if (!station->empty()) r.station_file = *station;
    if (units->size() == 1 && units->front() != "-") r.unit_serial = units->front();
    if (units->size() > 1 || (units->size() == 1 && units->front() == "-")) r.unit_serials = *units;
    const std::vector<sim::SimOptions> sim_units = simulated_units(*sim);
    r.sim = sim_units.front();
    if (sim_units.size() > 1) r.sim_sockets = sim_units;
    r.operator_name = terminal::resolve_operator(*operator_name);
    r.db_path = terminal::resolve_database_path(*db);
    r.fleet = terminal::resolve_fleet_target(*fleet_url);
    r.skip_prompts = *yes;
    r.report_writer = report::write_end_of_run_report;
    r.batch_report_writer = report::write_batch_report;
    std::optional<std::ofstream> junit_file;
    if (!junit->empty()) junit_file = open_junit(*junit);
    const bool interactive = !*yes && ::isatty(STDIN_FILENO) && ::isatty(STDERR_FILENO);
    TerminalFaces faces(interactive);
    const run::BatchOutcome batch = run::run_batch(
        r, [&](const run::SocketFace& which) -> run::RunEvents& { return faces.face(which); });
    faces.print(batch);
    if (junit_file) write_run_junit(*junit_file, *junit, batch);
    return terminal::exit_code_for(batch.status());
  };
}

const RegisterCommand kRegister{{"run",
                                 "run a procedure on a rig (default: the acceptance procedure on "
                                 "the built-in simulated rig) and record the verdict",
                                 setup}};

}  // namespace
}  // namespace hilt::cli
