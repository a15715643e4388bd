#include "harness/run/station_turntable.hpp"

#include "turntable/modbus_turntable.hpp"
#include "turntable/sim/sim_turntable.hpp"

namespace hilt::harness::run {

std::unique_ptr<turntable::Turntable> make_turntable(const Station& station, Clock& clock) {
  if (station.turntable.kind == TurntableKind::kSimulated)
    return std::make_unique<turntable::SimTurntable>(clock, station.limits,
                                                     station.site.table_zero_azimuth_deg);
  return std::make_unique<turntable::ModbusTurntable>(modbus_options(station));
}

}  // namespace hilt::harness::run
