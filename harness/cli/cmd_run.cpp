// hilt run [PROCEDURE] [--station FILE] [--unit SN] [--operator NAME] [--db FILE] [--sim-...]:
// the main job. Exit 0 pass, 1 fail, 2 error or abort.
#include <unistd.h>

#include <iostream>

#include "harness/cli/command.hpp"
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
  auto harmonic = std::make_shared<std::vector<double>>();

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
  sub.add_option("--db", *db, "results database (default $HILT_DB, else ./hilt.db)");
  auto fleet_url = std::make_shared<std::string>();
  sub.add_option("--fleet-url", *fleet_url,
                 "upload to this central PostgreSQL after the run (default $HILT_FLEET_URL, else "
                 "the station file's fleet url)");
  sub.add_flag("--yes,--non-interactive", *yes,
               "do not ask the procedure's operator prompts (skipped; also when stdin is not a "
               "terminal)");
  run::SimOptions& sim = request->sim;
  sub.add_option("--sim-encoder-delay", sim.encoder_delay_s,
                 "simulated unit: gyro-encoder asynchrony dt_ge, s (default 3.5e-4)")
      ->check(CLI::Range(-0.01, 0.01));
  sub.add_option("--sim-accel-delay", sim.accel_delay_s,
                 "simulated unit: gyro-accelerometer asynchrony dt_ga, s (default 5.2e-4)")
      ->check(CLI::Range(-0.01, 0.01));
  sub.add_option("--sim-hysteresis", sim.hysteresis_deg,
                 "simulated unit: inner encoder hysteresis (forward minus backward), deg");
  sub.add_option("--sim-encoder-harmonic", *harmonic,
                 "simulated unit: inner encoder first-harmonic error DEG[,PHASE_DEG]")
      ->delimiter(',')
      ->expected(1, 2);
  sub.add_option("--sim-seed", sim.seed, "simulated unit: noise seed (default 1)");
  sub.add_flag("--sim-ideal", sim.ideal,
               "simulated unit: every sensor error off (only the delays and quantisation)");
  sub.add_option("--sim-bit-error-rate", sim.bit_error_rate, "simulated link: bit error rate")
      ->check(CLI::Range(0.0, 1e-2));
  sub.add_option("--sim-frame-drop-rate", sim.frame_drop_rate,
                 "simulated link: fraction of NAV frames dropped")
      ->check(CLI::Range(0.0, 0.5));
  sub.add_option("--sim-table-zero-error", sim.table_zero_error_deg,
                 "simulated rig: the table zero's true azimuth minus the station's, deg (to "
                 "rehearse a wrong station file)");

  return [=]() {
    run::RunRequest r = *request;
    if (!station->empty()) r.station_file = *station;
    if (!unit->empty()) r.unit_serial = *unit;
    if (!operator_name->empty()) r.operator_name = *operator_name;
    if (!db->empty()) r.db_path = *db;
    if (!fleet_url->empty()) r.fleet_url = *fleet_url;
    if (!harmonic->empty()) {
      r.sim.harmonic_deg = (*harmonic)[0];
      if (harmonic->size() > 1) r.sim.harmonic_phase_deg = (*harmonic)[1];
    }
    r.interactive = !*yes && ::isatty(STDIN_FILENO) && ::isatty(STDERR_FILENO);
    r.terminal_progress = ::isatty(STDERR_FILENO);
    r.report_writer = [](db::ResultsStore& store, db::RunId run, const std::filesystem::path& dir) {
      return write_run_report(store, run, dir);
    };
    return run::run_job(r, std::cout).exit_code;
  };
}

const RegisterCommand kRegister{{"run",
                                 "run a procedure on a rig (default: the acceptance procedure on "
                                 "the built-in simulated rig) and record the verdict",
                                 setup}};

}  // namespace
}  // namespace hilt::harness
