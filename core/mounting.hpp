#pragma once
// A unit's nominal orientation on the table top (a batch fixture's socket, docs/batch.md): its
// attitude relative to the table in the NAV frame's convention (heading of the body y axis
// clockwise from north, pitch about x, roll about y; C = Rz(-yaw) Rx(pitch) Ry(roll)).

namespace hilt {

struct Mounting {
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
  bool is_zero() const noexcept { return yaw_deg == 0 && pitch_deg == 0 && roll_deg == 0; }
};

}  // namespace hilt
