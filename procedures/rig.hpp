#pragma once
// The rig a procedure runs on: a turntable, a link to the unit (typed commands out, the unit's
// byte stream in through one LinkPump) and a clock. Time is part of the rig: letting time pass on
// its clock is what delivers the unit's bytes to the pump's consumers. On hardware that is a real
// wait while the link is read; on the in-process simulated rig it steps the simulated world, so the
// same procedure code runs in virtual time. Implementations: harness/run/sim_rig (in-process),
// harness/run/hardware_rig (Modbus turntable + serial/TCP link, also used against `hilt sim`).
#include <cstdint>
#include <span>
#include <string>

#include "core/clock.hpp"
#include "rins_io/link_pump.hpp"
#include "rins_io/unit_commands.hpp"
#include "turntable/turntable.hpp"

namespace hilt::procedures {

class Rig {
 public:
  virtual ~Rig() = default;

  virtual turntable::Turntable& turntable() = 0;
  // clock().sleep_for(s) hands what the unit sends meanwhile to unit_stream()'s consumers, and
  // throws hilt::Error when the unit's link is lost (or a consumer stops the run).
  virtual Clock& clock() = 0;
  // The unit's stream: the rig's one pump (bytes, frames, and the link's events at their offsets).
  virtual rins_io::LinkPump& unit_stream() = 0;
  // The unit's commands, typed: the serial encoding on its line, or the link's own channel (the
  // Modbus unit's command block). Throws hilt::Error when the link is lost.
  virtual rins_io::UnitCommands& unit_commands() = 0;
  // One line for logs and records ("in-process simulated rig, seed 1", "Modbus TCP ...").
  virtual std::string description() const = 0;
  // The unit's link alone, as its spec ("modbus-tcp:127.0.0.1:1503?unit=1&timeout=0.05"): the
  // captures' sidecars record it. The rig's description when the rig has no such link.
  virtual std::string unit_link_description() const { return description(); }
  // One short wait of a batch's run for the others at a table step: on hardware the link is read
  // meanwhile (clock time passes); a simulated rig's virtual time stands still.
  virtual void wait_for_batch() { clock().sleep_for(0.02); }
};

}  // namespace hilt::procedures
