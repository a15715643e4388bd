#pragma once
// The attitude a unit reports when the table stands at an attitude and the unit is mounted on it:
// the table's attitude composed with the mounting (core/mounting.hpp), in the NAV convention.
#include "core/mounting.hpp"

namespace hilt::procedures {

struct Attitude {
  double heading_deg = 0.0;  // 0..360
  double pitch_deg = 0.0;
  double roll_deg = 0.0;  // -180..180
};

// C_unit = C_table * C_mounting; a zero mounting returns the table's attitude (heading wrapped).
Attitude mounted_attitude(const Attitude& table, const Mounting& mounting);

}  // namespace hilt::procedures
