#pragma once
// The in-process simulated rig's --sim-... options, the same for `hilt run` and `hilt serve`: the
// same sim::SimOptions as `hilt sim` (its site is the station's).
#include <CLI/CLI.hpp>

#include "sim/sim_options.hpp"

namespace hilt::cli {

// Adds the options to `sub`, filling `sim` and the rig's pacing `time_scale`.
void add_sim_options(CLI::App& sub, sim::SimOptions& sim, double& time_scale);

}  // namespace hilt::cli
