#pragma once
// The rig a procedure runs on: a turntable, a link to the unit (commands out, the
// unit's byte stream in) and a clock. Time is part of the rig: letting time pass on its clock is
// what delivers the unit's bytes to the sink. On hardware that is a real wait while the link is
// read; on the in-process simulated rig it steps the simulated world, so the same procedure code
// runs in virtual time. Implementations: harness/run/sim_rig (in-process), harness/run/hardware_rig
// (Modbus turntable + serial/TCP link, also used against `hilt sim`).
#include <cstdint>
#include <span>
#include <string>

#include "core/clock.hpp"
#include "rins_io/byte_sink.hpp"
#include "rins_io/link.hpp"
#include "turntable/turntable.hpp"

namespace hilt::procedures {

using ByteSink = rins::ByteSink;  // receives the unit's bytes exactly as they arrive

class Rig {
 public:
  virtual ~Rig() = default;

  virtual turntable::Turntable& turntable() = 0;
  // clock().sleep_for(s) delivers the bytes the unit sends meanwhile to the sink set below, and
  // throws hilt::Error when the unit's link is lost.
  virtual Clock& clock() = 0;
  // Where the unit's bytes go; nullptr drops them. Set before the first sleep.
  virtual void set_unit_sink(ByteSink* sink) = 0;
  // Writes one command frame to the unit; throws hilt::Error when the link is lost.
  virtual void send_to_unit(std::span<const std::uint8_t> frame) = 0;
  // One line for logs and records ("in-process simulated rig, seed 1", "Modbus TCP ...").
  virtual std::string description() const = 0;
  // The unit's link alone, as its spec ("modbus-tcp:127.0.0.1:1503?unit=1&timeout=0.05"): the
  // captures' sidecars record it. The rig's description when the rig has no such link.
  virtual std::string unit_link_description() const { return description(); }
  // What the unit's link counted itself since it was opened (the Modbus unit link: polls, records
  // lost in the unit's FIFO, restarts at their byte offsets in the stream delivered to the sink).
  // Empty for byte-stream links and the in-process rig.
  virtual rins::LinkReport unit_link_report() const { return {}; }
  // How many events unit_link_report() would hold (cheap; the report is a copy).
  virtual std::size_t unit_link_events_noted() const noexcept { return 0; }
};

}  // namespace hilt::procedures
