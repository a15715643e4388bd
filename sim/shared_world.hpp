#pragma once
// A World shared between threads of one process (`hilt sim`): the unit's link loop advances it
// and feeds it command bytes, a turntable server (Modbus, TT-MB-1) commands its turntable between
// steps. Every access goes through with_world(), which holds the one mutex for the call:
//   shared.with_world([&](World& w) { w.turntable().move_to(0, 90.0, 20.0, 50.0, w.now()); });
// Commands take effect at w.now(), the end of the last navigation cycle run.
#include <mutex>
#include <utility>

#include "rins_io/byte_sink.hpp"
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

// The host's bytes (commands), executed by the shared world between its steps: the input of the
// unit's stream server and of its Modbus server.
class WorldInput final : public rins_io::ByteSink {
 public:
  explicit WorldInput(SharedWorld& shared) : shared_(shared) {}
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    shared_.with_world([&](World& w) { w.receive(bytes); });
  }

 private:
  SharedWorld& shared_;
};

}  // namespace hilt::sim
