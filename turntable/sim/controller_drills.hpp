#pragma once
// How real TT-MB-1 controllers misbehave, as options of the simulated one (TurntableServer,
// `hilt sim --tt-...`; docs/turntable.md "Fault drills"). Every default is today's ideal
// controller; `hilt sim` turns on the scan cycle and settling of a real one by default.
//
// Times are wall-clock seconds (what the Modbus client lives in), except the *_at_s schedule,
// which is model (rig) time so that a drill lands at the same point of a procedure at any
// --time-scale.
#include <cstdint>

namespace hilt::turntable_sim {

struct ControllerDrills {
  // 1. Scan cycle: status and actual values refresh once per scan, so a command's effect shows a
  //    scan later (0: at every request, as an ideal controller).
  double scan_s = 0.0;
  // 2. Settling: after a position profile ends the axis overshoots the target by overshoot_deg and
  //    rings down over settle_s; it reports in-position only after that.
  double settle_s = 0.0;
  double overshoot_deg = 0.0;
  // 3. Late replies: every `late_every`-th reply comes `late_s` late (0: none); every reply up to
  //    `jitter_s` later (uniform, seeded).
  int late_every = 0;
  double late_s = 0.0;
  double jitter_s = 0.0;
  // 5. Every `lose_write_reply_every`-th write is executed but its reply is never sent.
  int lose_write_reply_every = 0;
  // 6. The next `busy_count` enable commands and mode writes answer exception 6 (busy); with
  //    `enable_fails` every enable answers exception 4 (device failure).
  int busy_count = 0;
  bool enable_fails = false;
  // 7, 8. Scheduled at model time (< 0: never): a reboot (registers at power-up values, remote
  //    control off, the axes stopped, every connection reset, `reboot_s` of silence), the same
  //    reboot leaving the connections half-open (no RST: the peer just goes silent), a latched
  //    amplifier fault, an emergency stop (held until cleared by the owner).
  double reboot_at_s = -1;
  double half_open_at_s = -1;
  double reboot_s = 2.0;
  double fault_at_s = -1;
  double estop_at_s = -1;
  std::uint64_t seed = 1;
};

}  // namespace hilt::turntable_sim
