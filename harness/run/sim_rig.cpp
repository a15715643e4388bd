#include "harness/run/sim_rig.hpp"

#include <chrono>
#include <optional>
#include <thread>

#include "turntable/sim/sim_turntable.hpp"

namespace hilt::run {

struct SimRig::Impl final : Clock, rins_io::ByteSink {
  Impl(const sim::SimOptions& o, const turntable::StationLimits& limits, double scale)
      : options(o),
        time_scale(scale),
        world(sim::world_config(o)),
        table(world.turntable(), *this, limits),
        commands([this](std::span<const std::uint8_t> frame) { world.receive(frame); }) {
    pump.add_frames(commands);
  }

  double now_s() override { return world.now(); }
  void sleep_for(double seconds) override {
    if (seconds <= 0) return;
    world.advance_to(world.now() + seconds, *this);
    if (time_scale > 0) pace();
  }
  // Holds the world's time to time_scale x the wall time since the first wait.
  void pace() {
    const auto wall_now = std::chrono::steady_clock::now();
    if (!pace_start) pace_start = {wall_now, world.now()};
    const std::chrono::duration<double> due((world.now() - pace_start->second) / time_scale);
    const auto wake = pace_start->first + std::chrono::duration_cast<std::chrono::nanoseconds>(due);
    if (wake > wall_now) std::this_thread::sleep_until(wake);
  }
  // The world's bytes, in virtual time (no reception time of the steady clock).
  void on_bytes(std::span<const std::uint8_t> bytes) override { pump.deliver(bytes, {}); }

  sim::SimOptions options;
  double time_scale;
  sim::World world;
  // The turntable backend on the world's table model, at the world's time (this clock).
  turntable_sim::SimTurntable table;
  rins_io::LinkPump pump;
  rins_io::SerialCommands commands;  // the unit's RINS-SER-1 input
  std::optional<std::pair<std::chrono::steady_clock::time_point, double>> pace_start;
};

SimRig::SimRig(const sim::SimOptions& options, const turntable::StationLimits& limits,
               double time_scale)
    : impl_(std::make_unique<Impl>(options, limits, time_scale)) {}
SimRig::~SimRig() = default;

turntable::Turntable& SimRig::turntable() { return impl_->table; }
Clock& SimRig::clock() { return *impl_; }
rins_io::LinkPump& SimRig::unit_stream() { return impl_->pump; }
rins_io::UnitCommands& SimRig::unit_commands() { return impl_->commands; }
sim::World& SimRig::world() noexcept { return impl_->world; }
void SimRig::wait_for_batch() { std::this_thread::sleep_for(std::chrono::milliseconds(1)); }

std::string SimRig::description() const {
  std::string text = "in-process simulated rig (virtual time), " + sim::describe(impl_->options);
  if (impl_->time_scale > 0)
    text += ", paced at " + std::to_string(impl_->time_scale) + "x real time";
  return text;
}

}  // namespace hilt::run
