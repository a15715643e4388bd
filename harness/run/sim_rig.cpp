#include "harness/run/sim_rig.hpp"

#include <sstream>

#include "sim/byte_sink.hpp"
#include "turntable/limits.hpp"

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

namespace {

// The world's turntable model behind the Turntable interface, acting at the world's time, with the
// station's limits checked before the model is touched (as a real controller's would be).
class WorldTurntable final : public turntable::Turntable {
 public:
  WorldTurntable(sim::World& world, const turntable::StationLimits& limits)
      : world_(world), limits_(limits) {}

  void connect() override {}
  turntable::Identity identify() override {
    return {3, 1, "in-process simulated turntable (TT-MB-1 geometry)"};
  }
  void enable() override { enabled_ = true; }
  void disable() noexcept override {
    if (enabled_) stop_all();
    enabled_ = false;
  }
  void move_to(turntable::Axis axis, double position_deg, double max_rate_dps,
               double accel_dps2) override {
    require_enabled("move");
    turntable::check_move(limits_, axis, position_deg, max_rate_dps, accel_dps2);
    world_.turntable().move_to(static_cast<int>(axis), position_deg, max_rate_dps, accel_dps2,
                               world_.now());
  }
  void move_axes(const std::array<double, turntable::kAxisCount>& positions_deg,
                 const std::array<double, turntable::kAxisCount>& max_rate_dps,
                 const std::array<double, turntable::kAxisCount>& accel_dps2) override {
    require_enabled("move");
    for (int k = 0; k < turntable::kAxisCount; ++k)
      turntable::check_move(limits_, static_cast<turntable::Axis>(k), positions_deg[k],
                            max_rate_dps[k], accel_dps2[k]);
    for (int k = 0; k < turntable::kAxisCount; ++k)
      world_.turntable().move_to(k, positions_deg[k], max_rate_dps[k], accel_dps2[k], world_.now());
  }
  void set_rate(turntable::Axis axis, double rate_dps, double accel_dps2) override {
    require_enabled("rate mode");
    turntable::check_rate(limits_, axis, rate_dps, accel_dps2);
    world_.turntable().set_rate(static_cast<int>(axis), rate_dps, accel_dps2, world_.now());
  }
  void stop_all() noexcept override {
    try {
      world_.turntable().stop_all(world_.now());
    } catch (...) {
    }
  }
  void clear_fault() override {}
  turntable::TurntableStatus status() override {
    const double t = world_.now();
    const sim::TurntableModel& model = world_.turntable();
    turntable::TurntableStatus s;
    s.ready = true;
    s.remote_enabled = enabled_;
    s.all_in_position = model.all_in_position(t);
    s.any_moving = model.any_moving(t);
    for (int k = 0; k < turntable::kAxisCount; ++k) {
      const sim::AxisState a = model.axis(k, t);
      s.axes[k].position_deg = a.angle_deg;
      s.axes[k].rate_dps = a.rate_dps;
      s.axes[k].in_position = a.in_position;
      s.axes[k].moving = a.moving;
    }
    return s;
  }
  bool wait_in_position(Clock& clock, double timeout_s) override {
    return wait_until(
        clock, [&] { return world_.turntable().all_in_position(world_.now()); }, timeout_s);
  }

 private:
  void require_enabled(const char* what) const {
    if (!enabled_)
      throw hilt::Error(std::string("simulated turntable: ") + what +
                        " refused: remote control is not enabled");
  }
  sim::World& world_;
  turntable::StationLimits limits_;
  bool enabled_ = false;
};

}  // namespace

struct SimRig::Impl final : Clock, sim::ByteSink {
  Impl(const SimOptions& o, const Station& station)
      : options(o), world(world_config(o, station)), table(world, station.limits) {}

  double now_s() override { return world.now(); }
  void sleep_for(double seconds) override {
    if (seconds > 0) world.advance_to(world.now() + seconds, *this);
  }
  void write(std::span<const std::uint8_t> bytes) override {
    if (sink) sink->on_bytes(bytes);
  }

  SimOptions options;
  sim::World world;
  WorldTurntable table;
  procedures::ByteSink* sink = nullptr;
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
  if (o.bit_error_rate != 0) out << ", bit error rate " << o.bit_error_rate;
  if (o.frame_drop_rate != 0) out << ", frame drop rate " << o.frame_drop_rate;
  return out.str();
}

}  // namespace hilt::harness::run
