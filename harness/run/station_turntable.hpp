#pragma once
// The turntable a station file describes, for every face that drives one (`hilt turntable`, the
// hardware rig of `hilt run`): the simulated table standing alone on `clock` (TT-MB-1 model, the
// station's limits and table zero), or the Modbus client with the station's endpoint, register map
// and limits. Not connected yet: the caller calls connect() and identify().
#include <memory>

#include "core/clock.hpp"
#include "harness/station/station.hpp"
#include "turntable/turntable.hpp"

namespace hilt::harness::run {

// `clock` must outlive the table (the Modbus backend does not use it).
std::unique_ptr<turntable::Turntable> make_turntable(const Station& station, Clock& clock);

}  // namespace hilt::harness::run
