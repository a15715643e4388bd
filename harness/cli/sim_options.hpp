#pragma once
// The in-process simulated rig's --sim-... options, the same for `hilt run` and `hilt serve`: the
// same sim::SimOptions as `hilt sim` (its site is the station's). Every option of the unit takes
// one value (every unit) or a comma list of one value per socket (docs/batch.md):
//   --sim-encoder-delay 3.5e-4,2.0e-4,3e-3
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "sim/sim_options.hpp"

namespace hilt::cli {

// The options as given: one list of values for each per-unit option, and the options of all.
struct SimOptionLists {
  sim::SimOptions all;  // what is not per unit (--sim-ideal, the harmonic), and the defaults
  std::vector<std::vector<std::string>> values;  // by per-unit option (sim_options.cpp)
};

// Adds the options to `sub`, filling `lists` and the rig's pacing `time_scale`.
void add_sim_options(CLI::App& sub, SimOptionLists& lists, double& time_scale);

// The units the lists describe: one SimOptions when every option has one value (socket k then
// gets seed + k, harness/run), else one per socket, seeds included (a single --sim-seed S gives
// S, S+1, ...). Throws InputError naming the option for a bad value, a value out of range, or
// lists of different lengths.
std::vector<sim::SimOptions> simulated_units(const SimOptionLists& lists);

}  // namespace hilt::cli
