#pragma once
// Where the rig stands: the position NAV_RESET gives the unit, and the azimuth of the turntable's
// zero (measured at installation). One struct for the station file, the procedures' engine and the
// simulated world; the defaults are the reference site of the simulator and the built-in station.
namespace hilt {

struct Site {
  double lat_deg = 40.0;   // geodetic latitude
  double lon_deg = 116.0;  // longitude, east positive
  double height_m = 50.0;  // ellipsoidal height
  // Azimuth of the table's zero, from north, positive towards east.
  double table_zero_azimuth_deg = 0.0;
};

}  // namespace hilt
