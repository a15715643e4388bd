#pragma once
// The geometry of a capture phase as the unit runs its rotation scheme (ICD RINS-SER-1), as a
// noise-free capture series: the encoder angles of every move, quantised like the unit's encoders,
// with a constant heading and zero velocity. The precision plan (precision_plan.hpp) runs the
// estimators on it; nothing here is used on measured data.
#include <span>
#include <string>
#include <vector>

#include "estimation/series.hpp"

namespace hilt::estimation {

// `blocks` times: for each inner rate in turn, `rest_s` at rest, then the scheme's steps 1..4
// (inner +360/-360 `cycles` times, outer +angle, inner again, outer -angle: trapezoidal moves
// without dwell); then `tail_s` at rest before the capture closes.
struct SchemeGeometry {
  std::vector<double> inner_rates_dps{6.0};
  int cycles = 1;  // inner cycles per SET_SCHEME
  int blocks = 1;  // rounds over the rates (a precision-targeted scheme runs one cycle each)
  double outer_rate_dps = 30.0;
  double outer_angle_deg = 180.0;
  double rest_s = 10.0;
  double tail_s = 0.1;
  double inner_accel_dps2 = 50.0;   // ICD: inner gimbal acceleration
  double outer_accel_dps2 = 100.0;  // ICD: outer gimbal acceleration
  double lat_deg = 40.0, height_m = 50.0;
  // Empty when valid, otherwise "<field> ...".
  std::string validate() const;
  // Rig time of the whole phase.
  double duration_s() const;
  // Rig time of one block (its rests and schemes, not the tail).
  double block_duration_s() const;
};

struct GeometrySeries {
  CaptureSeries series;
  std::vector<double> block_start_s;  // where each block's first rest begins
};

// The capture of a phase whose schemes run in the order given (each with its blocks and then its
// tail; the site is the first's). Throws hilt::InputError when a geometry is invalid or none given.
GeometrySeries geometry_series(std::span<const SchemeGeometry> phase);

}  // namespace hilt::estimation
