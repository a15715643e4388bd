#include "estimation/gravity.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace hilt::estimation {

double wgs84_gravity_mps2(double lat_deg, double height_m) noexcept {
  constexpr double kGammaEquator = 9.7803253359;     // m/s^2
  constexpr double kSomiglianaK = 0.00193185265241;  // (b gamma_p) / (a gamma_e) - 1
  constexpr double kFirstEccentricitySq = 0.00669437999013;
  const double s2 = std::pow(std::sin(lat_deg * kDegToRad), 2);
  const double gamma0 =
      kGammaEquator * (1.0 + kSomiglianaK * s2) / std::sqrt(1.0 - kFirstEccentricitySq * s2);
  // Free-air correction to second order in height (NIMA TR8350.2, eq. 4-3 approximated).
  return gamma0 - (3.087691e-6 - 4.3977e-9 * s2) * height_m + 0.72125e-12 * height_m * height_m;
}

}  // namespace hilt::estimation
