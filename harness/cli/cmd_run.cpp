// hilt run [PROCEDURE] [--station FILE] [--unit SN] [--operator NAME] [--db FILE] [--sim-...]:
// the main job. Exit 0 pass, 1 fail, 2 error or abort.
#include <unistd.h>

#include <iostream>

#include "harness/cli/command.hpp"
#include "harness/cli/sim_options.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/cli/terminal/progress_display.hpp"
#include "harness/cli/terminal/run_output.hpp"
#include "harness/report/report.hpp"
#include "harness/run/run_job.hpp"

namespace hilt::harness {
namespace {

Action setup(CLI::App& sub) {
  auto request = std::make_shared<run::RunRequest>();
  auto unit = std::make_shared<std::string>();
  auto operator_name = std::make_shared<std::string>();
  auto db = std::make_shared<std::string>();
  auto station = std::make_shared<std::string>();
  auto yes = std::make_shared<bool>(false);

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
  sub.add_option("--db", *db, kDbOptionHelp);
  auto fleet_url = std::make_shared<std::string>();
  sub.add_option("--fleet-url", *fleet_url,
                 "upload to this central PostgreSQL after the run (default $HILT_FLEET_URL, else "
                 "the station file's fleet url)");
  sub.add_flag("--yes,--non-interactive", *yes,
               "do not ask the procedure's operator prompts (skipped; also when stdin is not a "
               "terminal)");
  add_sim_options(sub, request->sim, request->sim_time_scale);

  return [=]() {
    run::RunRequest r = *request;
    if (!station->empty()) r.station_file = *station;
    if (!unit->empty()) r.unit_serial = *unit;
    r.operator_name = resolve_operator(*operator_name);
    r.db_path = resolve_database_path(*db);
    r.fleet = resolve_fleet_target(*fleet_url);
    r.skip_prompts = *yes;
    r.report_writer = write_end_of_run_report;
    const bool interactive = !*yes && ::isatty(STDIN_FILENO) && ::isatty(STDERR_FILENO);
    ProgressDisplay terminal(stderr, std::cout, ::isatty(STDERR_FILENO) != 0, interactive);
    return exit_code_for(run::run_job(r, terminal).result.status);
  };
}

const RegisterCommand kRegister{{"run",
                                 "run a procedure on a rig (default: the acceptance procedure on "
                                 "the built-in simulated rig) and record the verdict",
                                 setup}};

}  // namespace
}  // namespace hilt::harness
