#include "sim/site.hpp"

#include <cmath>

namespace hilt::sim {

double normal_gravity_mps2(double lat_rad, double height_m) noexcept {
  const double s = std::sin(lat_rad);
  return normal_gravity_from_sin2_mps2(s * s, height_m);
}

double normal_gravity_from_sin2_mps2(double s2, double height_m) noexcept {
  constexpr double kGammaEquator = 9.7803253359;
  constexpr double kSomiglianaK = 0.00193185265241;
  constexpr double kM = 0.00344978650684;  // omega^2 a^2 b / GM
  const double gamma0 = kGammaEquator * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kWgs84E2 * s2);
  const double h = height_m;
  return gamma0 * (1.0 - 2.0 / kWgs84A * (1.0 + kWgs84F + kM - 2.0 * kWgs84F * s2) * h +
                   3.0 * h * h / (kWgs84A * kWgs84A));
}

EarthRadii earth_radii(double lat_rad) noexcept {
  const double s = std::sin(lat_rad);
  return earth_radii_from_sin2(s * s);
}

EarthRadii earth_radii_from_sin2(double s2) noexcept {
  const double w = 1.0 - kWgs84E2 * s2;
  const double normal = kWgs84A / std::sqrt(w);
  return {normal * (1.0 - kWgs84E2) / w, normal};
}

Eigen::Vector3d w_ie_n(double lat_rad) noexcept {
  return {0.0, kEarthRateRps * std::cos(lat_rad), kEarthRateRps * std::sin(lat_rad)};
}

}  // namespace hilt::sim
