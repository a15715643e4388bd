#pragma once
// The pseudo-terminal a simulated device serves on (the unit's stream, the unit's Modbus RTU),
// and the stable path a host opens it by (as /dev/serial/by-id names a USB adapter).
#include <string>

namespace hilt::sim {

struct RawPty {
  int master = -1;  // the device's end
  int slave = -1;   // kept open by the device: the master never sees a hang-up between hosts
  std::string name;
};

// A pty pair with the slave raw at 460800 baud; throws hilt::Error "WHO: openpty: ...".
RawPty open_raw_pty(const std::string& who);

// Points `link_path` at `target`: a new link beside, renamed over the old, so the path never
// dangles for a host re-opening it; throws hilt::Error naming both.
void point_symlink(const std::string& link_path, const std::string& target);

}  // namespace hilt::sim
