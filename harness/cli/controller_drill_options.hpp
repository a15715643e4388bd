#pragma once
// `hilt sim`'s --tt-... and --modbus-... drill options: how the simulated TT-MB-1 controller
// misbehaves (turntable/sim/controller_drills.hpp; docs/turntable.md "Fault drills").
#include <CLI/CLI.hpp>

#include "turntable/sim/controller_drills.hpp"

namespace hilt::cli {

// hilt sim's defaults: a real controller's 10 ms scan and a 0.2 s ring-down of 0.01 deg after
// each move; everything else off.
turntable_sim::ControllerDrills default_sim_controller();

void add_controller_drill_options(CLI::App& sub, turntable_sim::ControllerDrills& drills);

// Throws hilt::InputError naming the option whose value is out of range.
void check_controller_drills(const turntable_sim::ControllerDrills& drills);

}  // namespace hilt::cli
