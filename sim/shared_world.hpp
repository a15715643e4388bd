#pragma once
// The worlds of `hilt sim` shared between threads: one per unit on the table (a batch fixture's
// units; one for a single unit), under one mutex. The units' link loop advances them and feeds
// them command bytes; a turntable server (Modbus TT-MB-1, ACL) commands the table between steps.
// Each unit's world carries its own copy of the table model: the table's commands go to the first
// and the others follow it under the one lock (with_table), and every world is advanced to the
// same time (run_paced), so the copies stay one table.
//   shared.with_table([&](TurntableModel& t, double now) { t.move_to(0, 90.0, 20.0, 50.0, now); });
// Commands take effect at w.now(), the end of the last navigation cycle run.
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "rins_io/byte_sink.hpp"
#include "sim/world.hpp"

namespace hilt::sim {

class SharedWorld {
 public:
  explicit SharedWorld(const WorldConfig& config) : SharedWorld(std::vector<WorldConfig>{config}) {}
  // One world per unit, in socket order.
  explicit SharedWorld(const std::vector<WorldConfig>& units) {
    for (const WorldConfig& c : units) worlds_.push_back(std::make_unique<World>(c));
  }

  std::size_t units() const noexcept { return worlds_.size(); }

  // The first unit's world (the one of a single-unit rig).
  template <class F>
  decltype(auto) with_world(F&& f) {
    return with_unit(0, std::forward<F>(f));
  }
  template <class F>
  decltype(auto) with_unit(std::size_t unit, F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::forward<F>(f)(*worlds_.at(unit));
  }
  // f(world) for every unit's world, in order, under the one lock.
  template <class F>
  void with_each(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::unique_ptr<World>& w : worlds_) f(*w);
  }
  // f(table, now) on the one table (the first unit's copy); the other units' copies then follow
  // it, under the same lock (a server's request runs once, whatever the number of units).
  template <class F>
  void with_table(F&& f) {
    std::lock_guard<std::mutex> lock(mutex_);
    World& first = *worlds_.front();
    std::forward<F>(f)(first.turntable(), first.now());
    for (std::size_t k = 1; k < worlds_.size(); ++k)
      worlds_[k]->turntable().follow(first.turntable());
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<World>> worlds_;
};

// The host's bytes (commands) for one unit, executed by its world between steps: the input of
// the unit's stream server and of its Modbus server.
class WorldInput final : public rins_io::ByteSink {
 public:
  explicit WorldInput(SharedWorld& shared, std::size_t unit = 0) : shared_(shared), unit_(unit) {}
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    shared_.with_unit(unit_, [&](World& w) { w.receive(bytes); });
  }

 private:
  SharedWorld& shared_;
  std::size_t unit_;
};

}  // namespace hilt::sim
