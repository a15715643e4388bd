#pragma once
// Attitude kinematics of the TT-MB-1 geometry. With all axes at zero the plate is level and the
// body y axis points along the table zero azimuth; the outer axis turns about the vertical
// (positive clockwise seen from above), the middle about body x (positive raises body y), the inner
// about body y (right-handed). So, with A0 the table zero azimuth (from north towards east):
//   C_b_n = Rz(-(A0 + outer)) * Rx(middle) * Ry(inner)     (n = East-North-Up, active rotations)
// Body heading/pitch/roll as the RINS ICD defines them: heading from north to the horizontal
// projection of body y (positive towards east), pitch the elevation of body y, roll right-handed
// about body y, which is the same Euler sequence: C_b_n = Rz(-heading) * Rx(pitch) * Ry(roll).
// East-North-Up is heading 0, pitch 0, roll 0.
#include <Eigen/Core>
#include <array>

#include "core/angles.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

struct Attitude {
  double heading_deg = 0;  // [0, 360)
  double pitch_deg = 0;    // [-90, 90]
  double roll_deg = 0;     // [-180, 180)
};

// Geometric axis angles (TT-MB-1 convention), indexed by Axis; each in [0, 360).
using AxisAngles = std::array<double, kAxisCount>;

Eigen::Matrix3d C_b_n_from_attitude(const Attitude& attitude);
// Inverse of C_b_n_from_attitude; at pitch +-90 deg (heading and roll coupled) roll is set to 0.
Attitude attitude_from_C_b_n(const Eigen::Matrix3d& C_b_n);

Eigen::Matrix3d C_b_n_from_axes(const AxisAngles& axes_deg, double table_zero_azimuth_deg);
// The axis angles that put the body at `attitude` on a table whose zero points at
// `table_zero_azimuth_deg`. Of the two gimbal solutions the one with the middle axis in
// [-90, 90] deg is chosen (wrapped to [0, 360) like the controller's positions).
AxisAngles axes_for_attitude(const Attitude& attitude, double table_zero_azimuth_deg);
Attitude attitude_for_axes(const AxisAngles& axes_deg, double table_zero_azimuth_deg);

// Speed and acceleration of a multi-axis move, per axis.
struct MoveProfile {
  std::array<double, kAxisCount> max_rate_dps{20, 20, 20};
  std::array<double, kAxisCount> accel_dps2{20, 20, 20};
};

// Commands the three axes (one simultaneous move) to put the body at `attitude`; returns the axis
// targets. Does not wait: follow with turntable::wait_in_position (in_position.hpp) on them.
// Refused by the station limits like any move.
AxisAngles set_attitude(Turntable& table, const Attitude& attitude, double table_zero_azimuth_deg,
                        const MoveProfile& profile = {});
// East-North-Up: heading 0, pitch 0, roll 0.
AxisAngles set_enu(Turntable& table, double table_zero_azimuth_deg,
                   const MoveProfile& profile = {});

}  // namespace hilt::turntable
