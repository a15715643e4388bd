#include "harness/cli/unit_drill_options.hpp"

namespace hilt::cli {

void add_unit_drill_options(CLI::App& sub, sim::UnitStreamDrills& d) {
  sub.add_option("--unit-line-drop-at", d.line_drop_at_s,
                 "unit: the line is lost at rig time S (pty closed and made anew, --pty-link "
                 "follows it; TCP connection reset and refused) (drill 9)");
  sub.add_option("--unit-line-down-s", d.line_down_s,
                 "unit: how long the line stays lost, rig seconds (2)");
  sub.add_option(
      "--unit-restart-at", d.restart_at_s,
      "unit: reboots at rig time S: silent for --unit-boot-time, then the cycle counter "
      "restarts at 0 with NAV invalid for --unit-align-s; the Modbus server also empties "
      "its FIFO, answers exception 6 while it boots and takes a new boot id (drill 10)");
  sub.add_option("--unit-boot-time", d.boot_s, "unit: rig seconds the restarted unit boots (1)");
  sub.add_option("--unit-align-s", d.align_s,
                 "unit: rig seconds of NAV invalid after the boot (1; the ICD names none)");
  sub.add_option("--unit-garbage-at", d.garbage_at_s,
                 "unit: a burst of random bytes (one pair in eight a false sync) at rig time S "
                 "(drill 11)");
  sub.add_option("--unit-garbage-bytes", d.garbage_bytes, "unit: bytes in the burst (64)");
  sub.add_option("--unit-nav-invalid-at", d.nav_invalid_at_s,
                 "unit: NAV frames with the validity bit off from rig time S (drill 11)");
  sub.add_option("--unit-nav-invalid-s", d.nav_invalid_s,
                 "unit: how long NAV stays invalid, rig seconds (1)");
}

}  // namespace hilt::cli
