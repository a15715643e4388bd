#pragma once
// The built-in in-process simulated rig: the sim::World (table + unit) in virtual time. Its clock
// is the world's time, so a wait of 120 s steps the world 120 s and delivers its frames; the whole
// acceptance procedure (about 2 h of rig time) runs in seconds, deterministically for a seed.
#include <memory>

#include "procedures/rig.hpp"
#include "sim/sim_options.hpp"
#include "sim/world.hpp"
#include "turntable/limits.hpp"

namespace hilt::run {

class SimRig final : public procedures::Rig {
 public:
  // The world of `options` (`hilt run --sim-...`, the site from the station); the turntable
  // backend on its table model, refusing what the station's limits refuse. `time_scale` > 0 paces
  // the virtual time to the wall clock at that many times real time (a run an operator can watch
  // on the panel); 0: as fast as the world computes.
  SimRig(const sim::SimOptions& options, const turntable::StationLimits& limits,
         double time_scale = 0.0);
  ~SimRig() override;

  turntable::Turntable& turntable() override;
  Clock& clock() override;
  rins_io::LinkPump& unit_stream() override;
  rins_io::UnitCommands& unit_commands() override;
  std::string description() const override;
  // Waits in wall time only: the world's virtual time stands still while the batch's other runs
  // catch up (each socket has its own world).
  void wait_for_batch() override;

  sim::World& world() noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::run
