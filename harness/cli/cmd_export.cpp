// hilt export --csv | --json: all measurements as one flat table for spreadsheets and SPC tools.
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>

#include "db/formats.hpp"
#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"

namespace hilt::harness {
namespace {

struct ExportOptions {
  std::optional<std::string> db;  // unset: $HILT_DB, then ./hilt.db
  bool csv = false;
  bool json = false;
  std::optional<std::string> since;
};

Action setup(CLI::App& sub) {
  auto options = std::make_shared<ExportOptions>();
  sub.add_option("--db", options->db, kDbOptionHelp);
  auto* csv = sub.add_flag("--csv", options->csv, "CSV (RFC 4180 quoting, header line)");
  auto* json = sub.add_flag("--json", options->json, "JSON array of row objects");
  csv->excludes(json);
  sub.add_option("--since", options->since, "only runs started at or after this UTC date/time");
  return [options]() {
    if (!options->csv && !options->json) throw InputError("choose --csv or --json");
    db::ExportFilter filter;
    if (options->since) filter.since_utc = db::normalize_utc(*options->since);
    db::ResultsStore store = db::open_existing(resolve_database_path(options->db));
    for (const std::string& line : db::describe_open(store)) spdlog::warn("{}", line);
    db::write_export(std::cout, options->csv ? db::ExportFormat::csv : db::ExportFormat::json,
                     store, filter);
    std::cout.flush();
    if (!std::cout) throw Error("export: writing to stdout failed");
    return kExitOk;
  };
}

const RegisterCommand kRegister{{"export", "export measurements as CSV or JSON", setup}};

}  // namespace
}  // namespace hilt::harness
