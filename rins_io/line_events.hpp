#pragma once
// What a byte-stream link (serial_link, tcp_link) records of its line lost and back: the
// "link_lost" and "link_restored" events at the byte offset delivered so far (Link::take_events()),
// and the "reconnects" counter (Link::counters(): empty until the line is first lost).
#include <chrono>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "rins_io/link.hpp"

namespace hilt::rins_io::detail {

class LineEvents {
 public:
  using Clock = std::chrono::steady_clock;

  void delivered(std::size_t bytes) noexcept { delivered_ += bytes; }
  void lost(const std::string& detail) {
    lost_at_ = Clock::now();
    lost_once_ = true;
    events_.push_back({delivered_, LinkEventKind::kLinkLost, detail});
  }
  // `what` is said of the link: "/dev/ttyUSB0 re-opened", "tcp:HOST:PORT reconnected".
  void restored(const std::string& what) {
    ++reconnects_;
    char gap[32];
    std::snprintf(gap, sizeof gap, "%.3g", std::chrono::duration<double>(since_lost()).count());
    events_.push_back({delivered_, LinkEventKind::kLinkRestored, what + " after " + gap + " s"});
  }
  Clock::duration since_lost() const noexcept { return Clock::now() - lost_at_; }

  std::vector<LinkEvent> take() { return std::exchange(events_, {}); }
  LinkCounters counters() const {
    if (!lost_once_) return {};  // never lost: the sidecar then has no link_stats
    return {{"reconnects", reconnects_}};
  }

 private:
  std::uint64_t delivered_ = 0;
  std::uint64_t reconnects_ = 0;
  bool lost_once_ = false;
  Clock::time_point lost_at_{};
  std::vector<LinkEvent> events_;  // not yet taken
};

}  // namespace hilt::rins_io::detail
