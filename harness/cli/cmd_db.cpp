// hilt db check | migrate | path: look after the results database file.
#include <filesystem>
#include <iostream>
#include <memory>

#include "db/results_store.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"

namespace hilt::cli {
namespace {

struct DbCommandOptions {
  std::optional<std::string> db;  // unset: $HILT_DB, then ./hilt.db
};

int check(const std::filesystem::path& path) {
  const db::CheckResult result = db::check_database(path);
  if (result.ok) {
    std::cout << "database " << path.string() << ": ok (schema version " << result.version;
    if (result.version < db::schema_version()) {
      std::cout << ", older than " << db::schema_version() << ": `hilt db migrate` upgrades it";
    }
    std::cout << ")\n";
    return terminal::kExitOk;
  }
  std::cout << "database " << path.string() << ": NOT OK\n";
  for (const std::string& problem : result.problems) std::cout << "  " << problem << '\n';
  return terminal::kExitError;
}

int migrate(const std::filesystem::path& path) {
  db::OpenOptions options;
  options.create_if_missing = false;
  options.recover_interrupted = false;  // migrate changes the schema only
  const db::ResultsStore store = db::ResultsStore::open(path, options);
  const db::OpenReport& report = store.open_report();
  if (report.version_found == report.version_now) {
    std::cout << "database " << path.string() << ": already at schema version "
              << report.version_now << '\n';
  } else {
    std::cout << "database " << path.string() << ": migrated from schema version "
              << report.version_found << " to " << report.version_now;
    if (report.backup) std::cout << "; backup " << report.backup->string();
    std::cout << '\n';
  }
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto options = std::make_shared<DbCommandOptions>();
  sub.add_option("--db", options->db, terminal::kDbOptionHelp);
  sub.require_subcommand(1);
  CLI::App* check_cmd =
      sub.add_subcommand("check", "PRAGMA integrity_check and foreign_key_check (exit 2: not ok)");
  CLI::App* migrate_cmd =
      sub.add_subcommand("migrate", "upgrade to this hilt's schema version (backup first)");
  CLI::App* path_cmd = sub.add_subcommand("path", "print the database file this command uses");
  for (CLI::App* nested : {check_cmd, migrate_cmd, path_cmd}) {
    nested->add_option("--db", options->db, terminal::kDbOptionHelp);
  }
  return [options, check_cmd, migrate_cmd]() {
    const std::filesystem::path path = terminal::resolve_database_path(options->db);
    if (check_cmd->parsed()) return check(path);
    if (migrate_cmd->parsed()) return migrate(path);
    std::cout << std::filesystem::absolute(path).string() << '\n';
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{{"db", "results database: check, migrate, path", setup}};

}  // namespace
}  // namespace hilt::cli
