// hilt run [PROCEDURE] [--station FILE] [--unit SN] [--operator NAME] [--db FILE] [--sim-...]:
// the main job. Exit 0 pass, 1 fail, 2 error or abort.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/sim_options.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/cli/terminal/progress_display.hpp"
#include "harness/cli/terminal/run_output.hpp"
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

void write_run_junit(std::ofstream& out, const std::string& path, const run::RunOutcome& outcome) {
  const db::ResultsStore store = db::open_existing(outcome.db_path);
  report::write_junit(out, {store.run(outcome.run)});
  out.flush();
  if (!out) throw Error("--junit " + path + ": writing failed");
}

Action setup(CLI::App& sub) {
  auto request = std::make_shared<run::RunRequest>();
  auto unit = std::make_shared<std::string>();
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
  sub.add_option("--unit", *unit,
                 "serial number of the unit under test (default on the "
                 "simulated rig: SIM-<seed>)");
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
  add_sim_options(sub, request->sim, request->sim_time_scale);

  return [=]() {
    run::RunRequest r = *request;
    if (!station->empty()) r.station_file = *station;
    if (!unit->empty()) r.unit_serial = *unit;
    r.operator_name = terminal::resolve_operator(*operator_name);
    r.db_path = terminal::resolve_database_path(*db);
    r.fleet = terminal::resolve_fleet_target(*fleet_url);
    r.skip_prompts = *yes;
    r.report_writer = report::write_end_of_run_report;
    std::optional<std::ofstream> junit_file;
    if (!junit->empty()) junit_file = open_junit(*junit);
    const bool interactive = !*yes && ::isatty(STDIN_FILENO) && ::isatty(STDERR_FILENO);
    terminal::ProgressDisplay display(stderr, std::cout, ::isatty(STDERR_FILENO) != 0, interactive);
    const run::RunOutcome outcome = run::run_job(r, display);
    if (junit_file) write_run_junit(*junit_file, *junit, outcome);
    return terminal::exit_code_for(outcome.result.status);
  };
}

const RegisterCommand kRegister{{"run",
                                 "run a procedure on a rig (default: the acceptance procedure on "
                                 "the built-in simulated rig) and record the verdict",
                                 setup}};

}  // namespace
}  // namespace hilt::cli
