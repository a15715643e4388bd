#include "harness/run/sim_rig.hpp"

#include "turntable/sim/sim_turntable.hpp"

namespace hilt::harness::run {

struct SimRig::Impl final : Clock, rins::ByteSink {
  Impl(const sim::SimOptions& o, const turntable::StationLimits& limits)
      : options(o), world(sim::world_config(o)), table(world.turntable(), *this, limits) {}

  double now_s() override { return world.now(); }
  void sleep_for(double seconds) override {
    if (seconds > 0) world.advance_to(world.now() + seconds, *this);
  }
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    if (sink) sink->on_bytes(bytes);
  }

  sim::SimOptions options;
  sim::World world;
  // The turntable backend on the world's table model, at the world's time (this clock).
  turntable::SimTurntable table;
  rins::ByteSink* sink = nullptr;
};

SimRig::SimRig(const sim::SimOptions& options, const turntable::StationLimits& limits)
    : impl_(std::make_unique<Impl>(options, limits)) {}
SimRig::~SimRig() = default;

turntable::Turntable& SimRig::turntable() { return impl_->table; }
Clock& SimRig::clock() { return *impl_; }
void SimRig::set_unit_sink(rins::ByteSink* sink) { impl_->sink = sink; }
void SimRig::send_to_unit(std::span<const std::uint8_t> frame) { impl_->world.receive(frame); }
sim::World& SimRig::world() noexcept { return impl_->world; }

std::string SimRig::description() const {
  return "in-process simulated rig (virtual time), " + sim::describe(impl_->options);
}

}  // namespace hilt::harness::run
