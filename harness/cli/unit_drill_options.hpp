#pragma once
// `hilt sim`'s --unit-... drill options of the unit's serial stream (sim/unit_stream_drills.hpp;
// docs/simulator.md, docs/turntable.md "Fault drills"). The restart options drive the unit's
// Modbus server too (cmd_sim.cpp copies them).
#include <CLI/CLI.hpp>

#include "sim/unit_stream_drills.hpp"

namespace hilt::cli {

void add_unit_drill_options(CLI::App& sub, sim::UnitStreamDrills& drills);

}  // namespace hilt::cli
