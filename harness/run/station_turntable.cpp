#include "harness/run/station_turntable.hpp"

#include <fmt/format.h>

#include <vector>

#include "core/error.hpp"
#include "procedures/loader.hpp"
#include "turntable/acl_turntable.hpp"
#include "turntable/modbus_turntable.hpp"
#include "turntable/sim/sim_turntable.hpp"

namespace hilt::run {

std::unique_ptr<turntable::Turntable> make_turntable(const station::Station& station,
                                                     Clock& clock) {
  if (station.turntable.kind == station::TurntableKind::kSimulated)
    return std::make_unique<turntable_sim::SimTurntable>(clock, station.limits,
                                                         station.site.table_zero_azimuth_deg);
  if (station::is_acl(station.turntable.kind))
    return std::make_unique<turntable::AclTurntable>(station::acl_options(station));
  return std::make_unique<turntable::ModbusTurntable>(station::modbus_options(station));
}

void check_controller_limits(turntable::Turntable& table, const station::Station& station,
                             const std::string& procedure) {
  if (!station::is_acl(station.turntable.kind)) return;
  table.connect();
  const std::optional<turntable::StationLimits> factory = table.controller_limits();
  if (!factory) return;
  turntable::StationLimits tight = station.limits;
  std::vector<std::string> lower;
  for (int k = 0; k < turntable::kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (station.turntable.acl.axes[i] <= 0) continue;
    const std::string axis = turntable::axis_name(static_cast<turntable::Axis>(k));
    auto& t = tight.axes[i];
    const auto& f = factory->axes[i];
    if (f.max_rate_dps < t.max_rate_dps) {
      lower.push_back(
          fmt::format("{} rate {} deg/s (station {})", axis, f.max_rate_dps, t.max_rate_dps));
      t.max_rate_dps = f.max_rate_dps;
    }
    if (f.max_accel_dps2 < t.max_accel_dps2) {
      lower.push_back(fmt::format("{} acceleration {} deg/s^2 (station {})", axis, f.max_accel_dps2,
                                  t.max_accel_dps2));
      t.max_accel_dps2 = f.max_accel_dps2;
    }
  }
  if (lower.empty()) return;
  try {
    procedures::resolve_procedure(procedure, tight);
  } catch (const InputError& e) {
    throw InputError(fmt::format(
        "refused before anything moved: the table's factory limits (:Limit:Absolute?) are below "
        "the station's ({}), and the procedure exceeds them: {}",
        fmt::join(lower, ", "), e.what()));
  }
}

}  // namespace hilt::run
