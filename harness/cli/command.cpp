#include "harness/cli/command.hpp"

namespace hilt::cli {
namespace {
std::vector<CommandInfo>& registry() {
  static std::vector<CommandInfo> commands;
  return commands;
}
}  // namespace

RegisterCommand::RegisterCommand(CommandInfo info) { registry().push_back(std::move(info)); }

const std::vector<CommandInfo>& registered_commands() { return registry(); }

}  // namespace hilt::cli
