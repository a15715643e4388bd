#pragma once
// The unit's serial-stream fault drills of `hilt sim` (drills 9-11 of docs/turntable.md "Fault
// drills"; docs/simulator.md): between the world and the stream server, the unit's bytes are
// rewritten as a misbehaving unit or line would deliver them. Times are rig seconds of the world (a
// frame's time from its counter).
//   9  line lost and back: the server drops the line at `line_drop_at_s` for `line_down_s`
//      (line_up() tells the paced loop when; UnitStreamServer::set_line_up does it);
//   10 unit restart: at `restart_at_s` the unit falls silent for `boot_s`, then its cycle counter
//      restarts at 0 and NAV is invalid for `align_s` (the ICD names no alignment time: ours);
//   11 a burst of `garbage_bytes` random bytes (one in eight a sync pair) at `garbage_at_s`, and
//      NAV frames with the validity bit off from `nav_invalid_at_s` for `nav_invalid_s`.
// Frames it rewrites get a new CRC; bytes that are no valid frame (--bit-error-rate) pass as they
// are. Not thread-safe: the paced loop's thread only.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "sim/random.hpp"

namespace hilt::sim {

struct UnitStreamDrills {
  std::optional<double> line_drop_at_s;
  double line_down_s = 2.0;
  std::optional<double> restart_at_s;
  double boot_s = 1.0;
  double align_s = 1.0;
  std::optional<double> garbage_at_s;
  int garbage_bytes = 64;
  std::optional<double> nav_invalid_at_s;
  double nav_invalid_s = 1.0;

  bool any() const noexcept {
    return line_drop_at_s || restart_at_s || garbage_at_s || nav_invalid_at_s;
  }
  // Throws hilt::InputError naming the option (--unit-...) whose value is out of range.
  void validate() const;
};

class UnitStreamDrillFilter {
 public:
  // `counter_start`: the world's counter of its first cycle (a frame's rig time comes from it).
  UnitStreamDrillFilter(UnitStreamDrills drills, std::uint32_t counter_start, std::uint64_t seed);

  // The world's bytes (whole frames) in, what the unit sends out appended to `out`.
  void apply(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out);
  // Whether the line is connected at rig time t (drill 9).
  bool line_up(double rig_s) const noexcept;

 private:
  // One valid frame (sync to CRC) out as the drills make it.
  void rewrite(std::span<const std::uint8_t> frame, std::vector<std::uint8_t>& out);
  void append_garbage(std::vector<std::uint8_t>& out);

  UnitStreamDrills drills_;
  std::uint32_t counter_start_;
  Random rng_;
  bool garbage_sent_ = false, restarted_ = false, booting_ = false;
  std::uint32_t restart_counter_ = 0;  // world counter whose frame is the restarted unit's 0
  std::vector<std::uint8_t> payload_;
};

}  // namespace hilt::sim
