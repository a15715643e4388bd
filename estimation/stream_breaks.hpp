#pragma once
// Where a capture's stream breaks because the unit restarted (its cycle counter began again:
// rins_io/counter_continuity.hpp), and the estimators' refusal to join the two sides into one
// stream. Kept apart from series.* so that its builder only calls it.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hilt::estimation {

struct StreamBreak {
  std::size_t points_before = 0;  // NAV points of the series before the restart
  std::uint32_t counter_before = 0, counter_after = 0;
};

// "the unit restarted after NAV point 30123 (counter 30200 then 0)".
std::string describe(const StreamBreak& b);

// Throws hilt::InputError naming `what` (the capture) and where the unit restarted, if it did:
// the data on the two sides are separate streams (time, navigation and compensation restarted).
void refuse_stream_breaks(const std::vector<StreamBreak>& breaks, const std::string& what);

}  // namespace hilt::estimation
