#pragma once
// The test site on the WGS-84 ellipsoid: normal gravity (Somigliana with the second-order
// free-air term), earth rate, radii of curvature. Shared by the true world and the unit's
// navigation computer, so at rest with ideal sensors they agree to rounding. Where the site is
// (hilt::Site) is core's: the station file, the procedures' engine and the world share it.
#include <Eigen/Core>

#include "core/site.hpp"

namespace hilt::sim {

inline constexpr double kEarthRateRps = 7.292115e-5;
inline constexpr double kWgs84A = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;
inline constexpr double kWgs84E2 = 0.00669437999013;
inline constexpr double kStandardGravity = 9.80665;  // for ug and ug/sqrt(Hz)

// WGS-84 normal gravity, m/s^2, at geodetic latitude and ellipsoidal height.
double normal_gravity_mps2(double lat_rad, double height_m) noexcept;
// The same from sin^2(latitude) (the navigation computer has the sine at hand).
double normal_gravity_from_sin2_mps2(double sin2_lat, double height_m) noexcept;

struct EarthRadii {
  double meridian_m;  // R_M, north-south curvature
  double normal_m;    // R_N, prime vertical
};
EarthRadii earth_radii(double lat_rad) noexcept;
EarthRadii earth_radii_from_sin2(double sin2_lat) noexcept;

// Earth rate in East-North-Up at a latitude.
Eigen::Vector3d w_ie_n(double lat_rad) noexcept;

}  // namespace hilt::sim
