// hilt: hardware-in-the-loop turntable test harness for dual-axis RINS asynchrony testing.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <map>

#include "core/error.hpp"
#include "core/version.hpp"
#include "harness/cli/command.hpp"
#include "harness/station/station_lock.hpp"

int main(int argc, char** argv) {
  using namespace hilt;
  using namespace hilt::cli;
  // Where station locks live (tests point it at their own directory).
  if (const char* dir = std::getenv("HILT_LOCK_DIR"); dir != nullptr && *dir != '\0')
    station::set_lock_directory(dir);
  CLI::App app{"hilt: hardware-in-the-loop turntable test harness for dual-axis RINS"};
  app.set_version_flag("--version", std::string(hilt::kVersion) + " (" + hilt::kGitHash + ")");
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.require_subcommand(1);

  std::vector<CommandInfo> commands = registered_commands();
  std::sort(commands.begin(), commands.end(),
            [](const CommandInfo& a, const CommandInfo& b) { return a.name < b.name; });
  std::map<CLI::App*, Action> actions;
  for (const CommandInfo& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    actions[sub] = command.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? terminal::kExitOk : terminal::kExitError;
  }

  auto logger = spdlog::stderr_color_mt("hilt");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%^%l%$: %v");

  for (auto& [sub, action] : actions) {
    if (!sub->parsed()) continue;
    try {
      return action();
    } catch (const hilt::Error& e) {
      std::cerr << "hilt " << sub->get_name() << ": error: " << e.what() << '\n';
      return terminal::kExitError;
    } catch (const std::exception& e) {
      std::cerr << "hilt " << sub->get_name() << ": internal error: " << e.what() << '\n';
      return terminal::kExitError;
    }
  }
  return terminal::kExitError;
}
