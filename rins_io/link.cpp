#include "rins_io/link.hpp"

namespace hilt::rins_io {

std::string_view to_string(LinkEventKind kind) noexcept {
  switch (kind) {
    case LinkEventKind::kLinkLost:
      return "link_lost";
    case LinkEventKind::kLinkRestored:
      return "link_restored";
    case LinkEventKind::kUnitRestart:
      return "unit_restart";
    case LinkEventKind::kCounterJump:
      return "counter_jump";
    case LinkEventKind::kFifoOverflow:
      return "fifo_overflow";
    case LinkEventKind::kCommand:
      return "command";
    case LinkEventKind::kCommandReply:
      return "command_reply";
  }
  return "unknown";
}

LinkCounters counted_since(const LinkCounters& before, const LinkCounters& now) {
  LinkCounters since;
  for (const auto& [name, value] : now) {
    std::uint64_t was = 0;
    for (const auto& [n, v] : before)
      if (n == name) was = v;
    since.emplace_back(name, value - was);
  }
  return since;
}

}  // namespace hilt::rins_io
