#pragma once
// WGS-84 normal gravity (Somigliana's formula with the free-air terms for height).

namespace hilt::estimation {

// Magnitude of normal gravity, m/s^2, at geodetic latitude `lat_deg` and ellipsoidal height
// `height_m`.
double wgs84_gravity_mps2(double lat_deg, double height_m) noexcept;

}  // namespace hilt::estimation
