#pragma once
// What a byte-stream link (serial_link, tcp_link) records of its line lost and back: the
// "link_lost" and "link_restored" events at the byte offset delivered so far, and the
// "reconnects" counter, as Link::report() gives them (empty until the line is first lost).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "rins_io/link.hpp"

namespace hilt::rins::detail {

class LineEvents {
 public:
  using Clock = std::chrono::steady_clock;

  void delivered(std::size_t bytes) noexcept { delivered_ += bytes; }
  void lost(const std::string& detail) {
    lost_at_ = Clock::now();
    events_.push_back({delivered_, "link_lost", detail});
  }
  // `what` is said of the link: "/dev/ttyUSB0 re-opened", "tcp:HOST:PORT reconnected".
  void restored(const std::string& what) {
    ++reconnects_;
    char gap[32];
    std::snprintf(gap, sizeof gap, "%.3g", std::chrono::duration<double>(since_lost()).count());
    events_.push_back({delivered_, "link_restored", what + " after " + gap + " s"});
  }
  Clock::duration since_lost() const noexcept { return Clock::now() - lost_at_; }

  LinkReport report() const {
    LinkReport r;
    if (events_.empty()) return r;  // never lost: the sidecar then has no link_stats
    r.counters.emplace_back("reconnects", reconnects_);
    r.events = events_;
    return r;
  }

 private:
  std::uint64_t delivered_ = 0;
  std::uint64_t reconnects_ = 0;
  Clock::time_point lost_at_{};
  std::vector<LinkEvent> events_;
};

}  // namespace hilt::rins::detail
