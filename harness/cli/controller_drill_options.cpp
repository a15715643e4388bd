#include "harness/cli/controller_drill_options.hpp"

#include <cmath>
#include <string>

#include "core/error.hpp"

namespace hilt::cli {
namespace {

void check_range(double value, double low, double high, const char* option, const char* unit) {
  if (!(value >= low && value <= high) || !std::isfinite(value))
    throw InputError(std::string(option) + " = " + std::to_string(value) + ": must be within [" +
                     std::to_string(low) + ", " + std::to_string(high) + "] " + unit);
}

}  // namespace

turntable_sim::ControllerDrills default_sim_controller() {
  turntable_sim::ControllerDrills d;
  d.scan_s = 0.010;
  d.settle_s = 0.2;
  d.overshoot_deg = 0.01;
  return d;
}

void add_controller_drill_options(CLI::App& sub, turntable_sim::ControllerDrills& d) {
  sub.add_option_function<double>(
      "--tt-scan-ms", [&d](double ms) { d.scan_s = ms / 1000; },
      "controller: status and actual values refresh every MS (10; 0: at every request)");
  sub.add_option("--tt-settle-s", d.settle_s,
                 "controller: ring-down after each move before in-position, s (0.2)");
  sub.add_option("--tt-overshoot", d.overshoot_deg,
                 "controller: overshoot past the target during the ring-down, deg (0.01)");
  sub.add_option("--modbus-late-every", d.late_every,
                 "controller: every Nth reply late by --modbus-late-s (0: none)");
  sub.add_option("--modbus-late-s", d.late_s, "controller: how late a late reply is, s");
  sub.add_option("--modbus-jitter-s", d.jitter_s,
                 "controller: every reply up to this much later (uniform), s");
  sub.add_option("--modbus-lose-write-reply-every", d.lose_write_reply_every,
                 "controller: every Nth write is executed but its reply lost (0: none)");
  sub.add_option("--tt-busy", d.busy_count,
                 "controller: the first N enable commands and mode writes answer exception 6");
  sub.add_flag("--tt-enable-fails", d.enable_fails,
               "controller: every enable answers exception 4 (device failure)");
  sub.add_option("--tt-reboot-at", d.reboot_at_s,
                 "controller: reboots at rig time S (connections reset, power-up registers; ACL: "
                 "lockout off, axes Off and unservoed)");
  sub.add_option("--tt-half-open-at", d.half_open_at_s,
                 "controller: reboots at rig time S leaving the connections half-open (silent)");
  sub.add_option("--tt-reboot-s", d.reboot_s, "controller: how long a reboot is silent, s (2)");
  sub.add_option(
      "--tt-fault-at", d.fault_at_s,
      "controller: latches an amplifier fault (5) at rig time S (ACL: a hardware interlock "
      "fault of --acl-fault-axis)");
  sub.add_option("--tt-estop-at", d.estop_at_s,
                 "controller: the emergency stop is pressed at rig time S (and held)");
}

void check_controller_drills(const turntable_sim::ControllerDrills& d) {
  check_range(d.scan_s * 1000, 0, 1000, "--tt-scan-ms", "ms");
  check_range(d.settle_s, 0, 10, "--tt-settle-s", "s");
  check_range(d.overshoot_deg, 0, 1, "--tt-overshoot", "deg");
  check_range(d.late_every, 0, 1e6, "--modbus-late-every", "");
  check_range(d.late_s, 0, 60, "--modbus-late-s", "s");
  check_range(d.jitter_s, 0, 10, "--modbus-jitter-s", "s");
  check_range(d.lose_write_reply_every, 0, 1e6, "--modbus-lose-write-reply-every", "");
  check_range(d.busy_count, 0, 1e6, "--tt-busy", "");
  check_range(d.reboot_s, 0, 600, "--tt-reboot-s", "s");
}

}  // namespace hilt::cli
