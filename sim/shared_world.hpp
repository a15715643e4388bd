#pragma once
// A World shared between threads of one process (`hilt sim`): the unit's link loop advances it
// and feeds it command bytes, a turntable server (Modbus, issue 5) commands its turntable between
// steps. Every access goes through with_world(), which holds the one mutex for the call:
//   shared.with_world([&](World& w) { w.turntable().move_to(0, 90.0, 20.0, 50.0, w.now()); });
// Commands take effect at w.now(), the end of the last navigation cycle run.
#include <mutex>
#include <utility>

#include "sim/world.hpp"

namespace hilt::sim {

class SharedWorld {
 public:
  explicit SharedWorld(const WorldConfig& config) : world_(config) {}

  template <class F>
  decltype(auto) with_world(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::forward<F>(f)(world_);
  }

 private:
  std::mutex mutex_;
  World world_;
};

}  // namespace hilt::sim
