#include "estimation/stream_breaks.hpp"

#include "core/error.hpp"

namespace hilt::estimation {

std::string describe(const StreamBreak& b) {
  return "the unit restarted after NAV point " + std::to_string(b.points_before) + " (counter " +
         std::to_string(b.counter_before) + " then " + std::to_string(b.counter_after) + ")";
}

void refuse_stream_breaks(const std::vector<StreamBreak>& breaks, const std::string& what) {
  if (breaks.empty()) return;
  std::string text = what + ": " + describe(breaks.front());
  if (breaks.size() > 1) text += " and " + std::to_string(breaks.size() - 1) + " more time(s)";
  throw InputError(text +
                   "; the two sides are separate streams (the unit's time, navigation and "
                   "compensation began again) and are not estimated as one (hilt decode shows "
                   "the counters; the capture's sidecar has the byte offset when hilt recorded "
                   "it)");
}

}  // namespace hilt::estimation
