#pragma once
// Expected durations of the unit's rotation scheme (ICD RINS-SER-1): used for progress and for the
// timeouts of the waits, never to decide that a scheme has finished (the unit's status says so).
#include "procedures/procedure.hpp"

namespace hilt::procedures {

inline constexpr double kInnerAccelDps2 = 50.0;   // ICD: inner gimbal acceleration
inline constexpr double kOuterAccelDps2 = 100.0;  // ICD: outer gimbal acceleration

// One run of the scheme (steps 1..4) at this inner rate, in seconds of rig time.
double scheme_duration_s(double inner_rate_dps, int cycles, double outer_rate_dps,
                         double outer_angle_deg) noexcept;
// The scheme at every listed rate in turn, with the rest before each; a precision-targeted one
// with max_cycles blocks (the most it runs).
double scheme_step_duration_s(const SchemeParams& scheme) noexcept;
// A precision-targeted scheme that stops after `blocks` blocks: each block one cycle at every rate
// with the rest before each, then the rest after the last (where the next block's first rest is).
double targeted_scheme_duration_s(const SchemeParams& scheme, int blocks) noexcept;
// Expected rig time of a whole step (0 for estimate/compensate/prompt).
double step_duration_s(const Step& step) noexcept;

}  // namespace hilt::procedures
