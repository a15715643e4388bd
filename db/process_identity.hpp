#pragma once
// Who is writing a run: host name, pid and a start token, so that a later open can tell whether the
// writer is gone. The token is "<boot id>:<start ticks>" from /proc on Linux, which makes a reused
// pid (or a reboot) distinguishable from the original writer.
#include <cstdint>
#include <string>

namespace hilt::db {

struct ProcessIdentity {
  std::string host;
  std::int64_t pid = 0;
  std::string start_token;  // empty when /proc is not available
};

ProcessIdentity current_process() noexcept;

// True when the process is (as far as this host can tell) still running. A process on another
// host is reported alive: it cannot be checked from here. A zombie counts as gone.
bool is_alive(const ProcessIdentity& writer) noexcept;

}  // namespace hilt::db
