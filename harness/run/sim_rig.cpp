#include "harness/run/sim_rig.hpp"

#include <chrono>
#include <optional>
#include <sstream>
#include <thread>

#include "sim/byte_sink.hpp"
#include "turntable/sim/sim_turntable.hpp"

namespace hilt::harness::run {

sim::WorldConfig world_config(const SimOptions& options, const Station& station) {
  sim::WorldConfig config;
  if (options.ideal) config.make_ideal();
  config.site.lat_deg = station.site.latitude_deg;
  config.site.lon_deg = station.site.longitude_deg;
  config.site.height_m = station.site.height_m;
  config.table_zero_azimuth_deg =
      station.site.table_zero_azimuth_deg + options.table_zero_error_deg;
  config.encoder_delay_s = options.encoder_delay_s;
  config.accel_delay_s = options.accel_delay_s;
  config.inner_encoder.hysteresis_deg = options.hysteresis_deg;
  config.inner_encoder.harmonic_amp_deg = options.harmonic_deg;
  config.inner_encoder.harmonic_phase_deg = options.harmonic_phase_deg;
  config.seed = options.seed;
  config.link.bit_error_rate = options.bit_error_rate;
  config.link.frame_drop_rate = options.frame_drop_rate;
  config.validate();
  return config;
}

struct SimRig::Impl final : Clock, sim::ByteSink {
  Impl(const SimOptions& o, const Station& station)
      : options(o),
        world(world_config(o, station)),
        table(world.turntable(), *this, station.limits) {}

  double now_s() override { return world.now(); }
  void sleep_for(double seconds) override {
    if (seconds <= 0) return;
    world.advance_to(world.now() + seconds, *this);
    if (options.time_scale > 0) pace();
  }
  // Holds the world's time to time_scale x the wall time since the first wait.
  void pace() {
    const auto wall_now = std::chrono::steady_clock::now();
    if (!pace_start) pace_start = {wall_now, world.now()};
    const std::chrono::duration<double> due((world.now() - pace_start->second) /
                                            options.time_scale);
    const auto wake = pace_start->first + std::chrono::duration_cast<std::chrono::nanoseconds>(due);
    if (wake > wall_now) std::this_thread::sleep_until(wake);
  }
  void write(std::span<const std::uint8_t> bytes) override {
    if (sink) sink->on_bytes(bytes);
  }

  SimOptions options;
  sim::World world;
  // The turntable backend on the world's table model, at the world's time (this clock).
  turntable::SimTurntable table;
  procedures::ByteSink* sink = nullptr;
  std::optional<std::pair<std::chrono::steady_clock::time_point, double>> pace_start;
};

SimRig::SimRig(const SimOptions& options, const Station& station)
    : impl_(std::make_unique<Impl>(options, station)) {}
SimRig::~SimRig() = default;

turntable::Turntable& SimRig::turntable() { return impl_->table; }
Clock& SimRig::clock() { return *impl_; }
void SimRig::set_unit_sink(procedures::ByteSink* sink) { impl_->sink = sink; }
void SimRig::send_to_unit(std::span<const std::uint8_t> frame) { impl_->world.receive(frame); }
sim::World& SimRig::world() noexcept { return impl_->world; }

std::string SimRig::description() const {
  const SimOptions& o = impl_->options;
  std::ostringstream out;
  out << "in-process simulated rig (virtual time), seed " << o.seed << ", encoder delay "
      << o.encoder_delay_s << " s, accelerometer delay " << o.accel_delay_s << " s";
  if (o.hysteresis_deg != 0) out << ", hysteresis " << o.hysteresis_deg << " deg";
  if (o.harmonic_deg != 0) out << ", encoder harmonic " << o.harmonic_deg << " deg";
  if (o.ideal) out << ", ideal sensors";
  if (o.time_scale > 0) out << ", paced at " << o.time_scale << "x real time";
  if (o.bit_error_rate != 0) out << ", bit error rate " << o.bit_error_rate;
  if (o.frame_drop_rate != 0) out << ", frame drop rate " << o.frame_drop_rate;
  return out.str();
}

}  // namespace hilt::harness::run
