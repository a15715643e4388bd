// hilt show RUN: one run with its traceability, steps, measurements, limits, verdicts, artifacts.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::cli {
namespace {

struct ShowOptions {
  std::optional<std::string> db;  // unset: $HILT_DB, then ./hilt.db
  db::RunId run = 0;
  bool json = false;
};

Action setup(CLI::App& sub) {
  auto options = std::make_shared<ShowOptions>();
  sub.add_option("--db", options->db, terminal::kDbOptionHelp);
  sub.add_option("RUN", options->run, "run id (see hilt history)")->required();
  sub.add_flag("--json", options->json, "JSON object for scripts");
  return [options]() {
    db::ResultsStore store = db::open_existing(terminal::resolve_database_path(options->db));
    for (const std::string& line : report::describe_open(store)) spdlog::warn("{}", line);
    const db::RunRecord run = store.run(options->run);  // RunNotFound: exit 2
    if (options->json) {
      report::write_run_json(std::cout, run);
    } else {
      report::write_run_text(std::cout, run);
    }
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{
    {"show", "show one run: steps, measurements, limits, verdicts", setup}};

}  // namespace
}  // namespace hilt::cli
