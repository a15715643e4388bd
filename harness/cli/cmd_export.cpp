// hilt export --csv | --json: all measurements as one flat table for spreadsheets and SPC tools.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/report/junit.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::cli {
namespace {

struct ExportOptions {
  std::optional<std::string> db;  // unset: $HILT_DB, then ./hilt.db
  bool csv = false;
  bool json = false;
  bool junit = false;
  std::vector<db::RunId> runs;
  std::optional<std::string> since;
};

// The given runs, or every run (since --since), oldest first, as JUnit XML.
void export_junit(const db::ResultsStore& store, const ExportOptions& options) {
  std::vector<db::RunRecord> records;
  if (!options.runs.empty()) {
    for (const db::RunId id : options.runs) records.push_back(store.run(id));
  } else {
    db::HistoryFilter filter;
    if (options.since) filter.since_utc = db::normalize_utc(*options.since);
    const std::vector<db::RunSummary> runs = store.history(filter);
    for (auto it = runs.rbegin(); it != runs.rend(); ++it) records.push_back(store.run(it->id));
  }
  report::write_junit(std::cout, records);
}

Action setup(CLI::App& sub) {
  auto options = std::make_shared<ExportOptions>();
  sub.add_option("--db", options->db, terminal::kDbOptionHelp);
  auto* csv = sub.add_flag("--csv", options->csv, "CSV (RFC 4180 quoting, header line)");
  auto* json = sub.add_flag("--json", options->json, "JSON array of row objects");
  auto* junit = sub.add_flag("--junit", options->junit,
                             "JUnit XML of the runs given (default: every run), one testsuite "
                             "per run");
  csv->excludes(json, junit);
  json->excludes(junit);
  sub.add_option("RUN", options->runs, "with --junit: the runs to export (see hilt history)")
      ->needs(junit);
  sub.add_option("--since", options->since, "only runs started at or after this UTC date/time");
  return [options]() {
    if (!options->csv && !options->json && !options->junit)
      throw InputError("choose --csv, --json or --junit");
    db::ExportFilter filter;
    if (options->since) filter.since_utc = db::normalize_utc(*options->since);
    db::ResultsStore store = db::open_existing(terminal::resolve_database_path(options->db));
    for (const std::string& line : report::describe_open(store)) spdlog::warn("{}", line);
    if (options->junit) {
      export_junit(store, *options);
      std::cout.flush();
      if (!std::cout) throw Error("export: writing to stdout failed");
      return terminal::kExitOk;
    }
    report::write_export(std::cout,
                         options->csv ? report::ExportFormat::csv : report::ExportFormat::json,
                         store, filter);
    std::cout.flush();
    if (!std::cout) throw Error("export: writing to stdout failed");
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{
    {"export", "export measurements as CSV or JSON, or runs as JUnit XML", setup}};

}  // namespace
}  // namespace hilt::cli
