#include "procedures/measurement_names.hpp"

#include <array>
#include <iomanip>
#include <sstream>

namespace hilt::procedures {

namespace {
namespace m = measurement;
constexpr std::array kLimitable = {
    m::kNavFrames,
    m::kFrameLossPct,
    m::kCrcErrorPct,
    m::kCounterGaps,
    m::kDtGe,
    m::kDtGeAbs,
    m::kHysteresis,
    m::kHysteresisAbs,
    m::kHysteresisSignificant,
    m::kRSquared,
    m::kLinear,
    m::kRates,
    m::kDtGa,
    m::kDtGaAbs,
    m::kFlips,
    m::kFlipsConsistent,
    m::kHeadingError,
    m::kPitchError,
    m::kRollError,
};
}  // namespace

std::span<const MeasurementInfo> limitable_measurements() noexcept { return kLimitable; }

const MeasurementInfo* find_limitable_measurement(std::string_view name) noexcept {
  for (const MeasurementInfo& info : kLimitable)
    if (info.name == name) return &info;
  return nullptr;
}

std::string stair_at_rate_name(double rate_dps) {
  std::ostringstream name;
  name << std::setprecision(3) << "stair_deg_at_" << rate_dps << "_dps";
  return name.str();
}

const MeasurementInfo* stderr_measurement(std::string_view estimate) noexcept {
  static constexpr std::array<std::pair<const MeasurementInfo*, const MeasurementInfo*>, 3> kPairs =
      {{{&m::kDtGe, &m::kDtGeStderr},
        {&m::kDtGa, &m::kDtGaStderr},
        {&m::kHysteresis, &m::kHysteresisStderr}}};
  for (const auto& [value, stderr_info] : kPairs)
    if (value->name == estimate) return stderr_info;
  return nullptr;
}

}  // namespace hilt::procedures
