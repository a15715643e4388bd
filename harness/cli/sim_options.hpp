#pragma once
// The simulated rig's --sim-... options, the same for `hilt run` and `hilt serve`.
#include <CLI/CLI.hpp>
#include <memory>
#include <vector>

#include "harness/run/sim_rig.hpp"

namespace hilt::harness {

// Adds the options to `sub`, filling `sim`; call the returned function once the command line is
// parsed (it applies what needs more than one value).
std::function<void()> add_sim_options(CLI::App& sub, run::SimOptions& sim);

}  // namespace hilt::harness
