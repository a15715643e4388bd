#pragma once
// The built-in in-process simulated rig: the sim::World (table + unit) in virtual time. Its clock
// is the world's time, so a wait of 120 s steps the world 120 s and delivers its frames; the whole
// acceptance procedure (about 2 h of rig time) runs in seconds, deterministically for a seed.
#include <memory>

#include "harness/station/station.hpp"
#include "procedures/rig.hpp"
#include "sim/world.hpp"

namespace hilt::harness::run {

// The simulated unit's error sources, from `hilt run --sim-...`. Defaults: the reference paper's
// delays and the ICD's sensor grade.
struct SimOptions {
  double encoder_delay_s = 3.5e-4;
  double accel_delay_s = 5.2e-4;
  double hysteresis_deg = 0.0;  // inner encoder, forward minus backward
  double harmonic_deg = 0.0;    // inner encoder first-harmonic installation error
  double harmonic_phase_deg = 0.0;
  std::uint64_t seed = 1;
  bool ideal = false;  // every sensor error off except the delays and quantisation
  double bit_error_rate = 0.0;
  double frame_drop_rate = 0.0;
  // Where the unit really stands relative to the station's table zero (a wrong station file).
  double table_zero_error_deg = 0.0;
  // > 0: the virtual time is paced to the wall clock at this many times real time (a run an
  // operator can watch on the panel); 0: as fast as the world computes.
  double time_scale = 0.0;
};

sim::WorldConfig world_config(const SimOptions& options, const Station& station);

class SimRig final : public procedures::Rig {
 public:
  SimRig(const SimOptions& options, const Station& station);
  ~SimRig() override;

  turntable::Turntable& turntable() override;
  Clock& clock() override;
  void set_unit_sink(procedures::ByteSink* sink) override;
  void send_to_unit(std::span<const std::uint8_t> frame) override;
  std::string description() const override;

  sim::World& world() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::harness::run
