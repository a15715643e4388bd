#include "turntable/sim/sim_turntable.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "sim/turntable_model.hpp"
#include "turntable/faults.hpp"
#include "turntable/register_map.hpp"

namespace hilt::turntable_sim {

using namespace hilt::turntable;  // the client's vocabulary: axes, limits, register maps
namespace {
// The simulated table is a TT-MB-1: its fault texts.
const RegisterMap& reference_map() {
  static const RegisterMap map = tt_mb_1_map();
  return map;
}
}  // namespace

SimTurntable::SimTurntable(sim::TurntableModel& model, Clock& clock, StationLimits limits)
    : model_(model), clock_(clock), limits_(limits) {}

SimTurntable::SimTurntable(Clock& clock, StationLimits limits, double table_zero_azimuth_deg)
    : owned_(std::make_unique<sim::TurntableModel>(sim::TurntableModel::reference_limits(),
                                                   table_zero_azimuth_deg)),
      model_(*owned_),
      clock_(clock),
      limits_(limits) {}

SimTurntable::~SimTurntable() {
  if (enabled_) disable();
}

void SimTurntable::connect() {}

Identity SimTurntable::identify() {
  return {kAxisCount, 0, "simulated turntable (in-process, TT-MB-1 model)"};
}

void SimTurntable::enable() {
  const TurntableStatus s = status();
  if (s.emergency_stop || s.fault)
    throw FaultError("enable refused: " + fault_description(s) + " (simulated turntable)");
  enabled_ = true;
}

void SimTurntable::disable() noexcept {
  stop_all();
  if (enabled_) spdlog::info("turntable: all axes stopped, remote control disabled (simulated)");
  enabled_ = false;
}

void SimTurntable::require_enabled(const char* what) const {
  if (!enabled_) throw Error(fmt::format("{}: remote control is not enabled (enable first)", what));
}

void SimTurntable::move_to(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) {
  check_move(limits_, axis, position_deg, max_rate_dps, accel_dps2);
  require_enabled("move");
  model_.move_to(static_cast<int>(axis), wrap_360(position_deg), max_rate_dps, accel_dps2,
                 clock_.now_s());
}

void SimTurntable::move_axes(const std::array<double, kAxisCount>& positions_deg,
                             const std::array<double, kAxisCount>& max_rate_dps,
                             const std::array<double, kAxisCount>& accel_dps2) {
  for (int k = 0; k < kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    check_move(limits_, static_cast<Axis>(k), positions_deg[i], max_rate_dps[i], accel_dps2[i]);
  }
  require_enabled("move axes");
  const double t = clock_.now_s();
  for (int k = 0; k < kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    model_.move_to(k, wrap_360(positions_deg[i]), max_rate_dps[i], accel_dps2[i], t);
  }
}

void SimTurntable::set_rate(Axis axis, double rate_dps, double accel_dps2) {
  check_rate(limits_, axis, rate_dps, accel_dps2);
  require_enabled("rate");
  model_.set_rate(static_cast<int>(axis), rate_dps, accel_dps2, clock_.now_s());
}

void SimTurntable::stop_all() noexcept {
  try {
    model_.stop_all(clock_.now_s());
  } catch (const std::exception& e) {
    spdlog::error("turntable: stop all (simulated): {}", e.what());
  }
}

void SimTurntable::clear_fault() {
  if (estop_) throw Error("clear fault: emergency stop still active (simulated turntable)");
  fault_code_ = 0;
}

TurntableStatus SimTurntable::status() {
  const double t = clock_.now_s();
  TurntableStatus s;
  s.emergency_stop = estop_;
  s.fault_code = fault_code_;
  if (fault_code_ != 0) s.fault_name = fault_name(reference_map(), fault_code_);
  s.fault = fault_code_ != 0;
  s.ready = !estop_ && !s.fault;
  s.remote_enabled = enabled_;
  s.all_in_position = true;
  for (int k = 0; k < kAxisCount; ++k) {
    const sim::AxisState a = model_.axis(k, t);
    AxisStatus& out = s.axes[static_cast<std::size_t>(k)];
    out.position_deg = a.angle_deg;
    out.rate_dps = a.rate_dps;
    out.in_position = a.in_position;
    out.moving = a.moving;
    s.all_in_position = s.all_in_position && a.in_position;
    s.any_moving = s.any_moving || a.moving;
  }
  return s;
}

void SimTurntable::set_emergency_stop(bool active) noexcept {
  estop_ = active;
  if (active) {
    stop_all();
    enabled_ = false;
    fault_code_ = 3;
    spdlog::warn("turntable: emergency stop (simulated): all axes stopped, disabled");
  }
}

}  // namespace hilt::turntable_sim
