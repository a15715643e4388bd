// hilt report RUN [--db FILE] [--out DIR]: writes the run's self-contained HTML report.
#include <spdlog/spdlog.h>

#include <iostream>
#include <optional>
#include <string>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/report/report.hpp"

namespace hilt::cli {
namespace {

struct ReportArgs {
  db::RunId run = 0;
  std::optional<std::string> db_path;
  std::optional<std::string> out_dir;
};

Action setup_report(CLI::App& sub) {
  auto args = std::make_shared<ReportArgs>();
  sub.add_option("RUN", args->run, "run id (see hilt history)")
      ->required()
      ->check(CLI::PositiveNumber);
  sub.add_option("--db", args->db_path, "results database (default: $HILT_DB, else ./hilt.db)");
  sub.add_option("--out", args->out_dir,
                 "directory of the report (default: the directory of the run's capture)");
  return [args]() {
    db::OpenOptions open;
    open.create_if_missing = false;  // a report never creates a database
    open.migrate = false;            // nor changes its schema: `hilt db migrate` does
    db::ResultsStore store =
        db::ResultsStore::open(terminal::resolve_database_path(args->db_path), open);
    try {
      const std::filesystem::path out = args->out_dir
                                            ? std::filesystem::path(*args->out_dir)
                                            : report::default_report_dir(store, args->run);
      const std::filesystem::path path = report::write_run_report(store, args->run, out);
      std::cout << path.string() << '\n';
    } catch (const db::RunNotFound&) {
      throw hilt::InputError("no run " + std::to_string(args->run) + " in " +
                             store.path().string() + " (hilt history lists the runs)");
    }
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{
    {"report", "write a run's self-contained HTML report (plots, limits, traceability)",
     setup_report}};

}  // namespace
}  // namespace hilt::cli
