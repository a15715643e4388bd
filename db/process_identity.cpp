#include "db/process_identity.hpp"

#include <signal.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <fstream>
#include <sstream>

namespace hilt::db {
namespace {

std::string host_name() noexcept {
  std::array<char, 256> buffer{};
  if (gethostname(buffer.data(), buffer.size() - 1) != 0) return "unknown";
  return buffer.data();
}

std::string boot_id() noexcept {
  std::ifstream file("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(file, id);
  return id;
}

// Fields 3 (state) and 22 (start time in clock ticks since boot) of /proc/PID/stat. The command
// name (field 2) may hold spaces and parentheses, so parse after the last ')'.
struct ProcStat {
  bool found = false;
  char state = '?';
  std::string start_ticks;
};

ProcStat read_proc_stat(std::int64_t pid) noexcept {
  ProcStat stat;
  std::ifstream file("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(file, line)) return stat;
  const auto close = line.rfind(')');
  if (close == std::string::npos) return stat;
  std::istringstream fields(line.substr(close + 1));
  std::string field;
  for (int index = 3; fields >> field; ++index) {
    if (index == 3) stat.state = field.empty() ? '?' : field[0];
    if (index == 22) {
      stat.start_ticks = field;
      stat.found = true;
      break;
    }
  }
  return stat;
}

}  // namespace

ProcessIdentity current_process() noexcept {
  ProcessIdentity self;
  self.host = host_name();
  self.pid = static_cast<std::int64_t>(getpid());
  const ProcStat stat = read_proc_stat(self.pid);
  const std::string boot = boot_id();
  if (stat.found && !boot.empty()) self.start_token = boot + ":" + stat.start_ticks;
  return self;
}

bool is_alive(const ProcessIdentity& writer) noexcept {
  if (writer.host != host_name()) return true;
  if (writer.pid <= 0) return false;
  const ProcStat stat = read_proc_stat(writer.pid);
  if (stat.found) {
    if (stat.state == 'Z' || stat.state == 'X') return false;
    if (writer.start_token.empty()) return true;
    return writer.start_token == boot_id() + ":" + stat.start_ticks;
  }
  if (std::ifstream("/proc/self/stat")) return false;  // /proc works and the pid is not there
  return kill(static_cast<pid_t>(writer.pid), 0) == 0 || errno == EPERM;
}

}  // namespace hilt::db
