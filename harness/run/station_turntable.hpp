#pragma once
// The turntable a station file describes, for every face that drives one (`hilt turntable`, the
// hardware rig of `hilt run`): the simulated table standing alone on `clock` (TT-MB-1 model, the
// station's limits and table zero), or the Modbus client with the station's endpoint, register map
// and limits. Not connected yet: the caller calls connect() and identify().
#include <memory>
#include <string>

#include "core/clock.hpp"
#include "harness/station/station.hpp"
#include "turntable/turntable.hpp"

namespace hilt::run {

// `clock` must outlive the table (the Modbus backend does not use it).
std::unique_ptr<turntable::Turntable> make_turntable(const station::Station& station, Clock& clock);

// A table whose controller reports its own (factory) limits (ACL): connects, and refuses a
// procedure that exceeds them before anything moves (InputError naming the axis, the procedure's
// value and the limit). Other tables: nothing.
void check_controller_limits(turntable::Turntable& table, const station::Station& station,
                             const std::string& procedure);

}  // namespace hilt::run
