#pragma once
// The Turntable on the in-process simulated world: commands go straight to a sim::TurntableModel
// at the rig Clock's time. In the in-process simulated rig the world's clock is passed in, so a
// turntable::wait_in_position() on that clock advances the world (virtual time); standalone (e.g.
// `hilt turntable` with a simulated station) it owns its model and runs on the steady clock.
// Same safety rules as the Modbus backend: station limits checked first, enable required.
#include <memory>

#include "core/clock.hpp"
#include "turntable/limits.hpp"
#include "turntable/turntable.hpp"

namespace hilt::sim {
class TurntableModel;
}

namespace hilt::turntable_sim {

class SimTurntable final : public turntable::Turntable {
 public:
  // Drives `model` (owned by the world) at `clock`'s time.
  SimTurntable(sim::TurntableModel& model, Clock& clock, turntable::StationLimits limits);
  // Owns a TT-MB-1 model with the given table zero azimuth.
  SimTurntable(Clock& clock, turntable::StationLimits limits, double table_zero_azimuth_deg);
  ~SimTurntable() override;

  void connect() override;
  turntable::Identity identify() override;
  void enable() override;
  void disable() noexcept override;
  void move_to(turntable::Axis axis, double position_deg, double max_rate_dps,
               double accel_dps2) override;
  void move_axes(const std::array<double, turntable::kAxisCount>& positions_deg,
                 const std::array<double, turntable::kAxisCount>& max_rate_dps,
                 const std::array<double, turntable::kAxisCount>& accel_dps2) override;
  void set_rate(turntable::Axis axis, double rate_dps, double accel_dps2) override;
  void stop_all() noexcept override;
  void clear_fault() override;
  turntable::TurntableStatus status() override;

  // Fault drills: an emergency stop stops the axes, disables and latches fault 3.
  void set_emergency_stop(bool active) noexcept;
  sim::TurntableModel& model() noexcept { return model_; }
  bool enabled() const noexcept { return enabled_; }

 private:
  void require_enabled(const char* what) const;
  std::unique_ptr<sim::TurntableModel> owned_;
  sim::TurntableModel& model_;
  Clock& clock_;
  turntable::StationLimits limits_;
  bool enabled_ = false;
  bool estop_ = false;
  int fault_code_ = 0;
};

}  // namespace hilt::turntable_sim
