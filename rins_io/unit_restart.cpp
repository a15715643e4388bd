#include "rins_io/unit_restart.hpp"

#include <cstdio>

#include "rins_io/messages.hpp"

namespace hilt::rins_io {

std::string UnitRestartRule::describe_counter_restart() const {
  const std::uint32_t before = continuity_.restart_before();
  char text[160];
  std::snprintf(text, sizeof text,
                "cycle counter began again after counter %u (unit time %.3f s), counting again "
                "from %u",
                before, before / kNavRateHz, continuity_.restart_first());
  return text;
}

}  // namespace hilt::rins_io
