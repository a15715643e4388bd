#pragma once
// Subcommand registry of the hilt executable. Each cmd_*.cpp registers one subcommand at static
// initialisation, so adding a command touches only its own file and harness/CMakeLists.txt.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "harness/cli/terminal/exit_codes.hpp"

namespace hilt::cli {

// What runs once the command line is parsed; returns the process exit code.
using Action = std::function<int()>;
// Adds the subcommand's options (and nested subcommands) to `sub`, returns its action.
using CommandSetup = Action (*)(CLI::App& sub);

struct CommandInfo {
  std::string name;
  std::string description;
  CommandSetup setup;
};

struct RegisterCommand {
  explicit RegisterCommand(CommandInfo info);
};

const std::vector<CommandInfo>& registered_commands();

}  // namespace hilt::cli
