#pragma once
// A rig of real links: the turntable over Modbus (TCP or RTU, the station's register map) and the
// unit over a serial port or a TCP serial device server. Used for real hardware and for `hilt sim`
// behind real links. Its clock is the steady clock; letting time pass pumps the unit's link.
#include <memory>

#include "procedures/rig.hpp"
#include "rins_io/link.hpp"

namespace hilt::run {

class HardwareRig final : public procedures::Rig {
 public:
  // Opens the unit's link (throws rins_io::LinkError naming it); the turntable connects when the
  // engine calls connect(). The turntable may be any backend (tests pass their own).
  HardwareRig(std::unique_ptr<turntable::Turntable> table, std::unique_ptr<rins_io::Link> link);
  ~HardwareRig() override;

  turntable::Turntable& turntable() override;
  Clock& clock() override;
  rins_io::LinkPump& unit_stream() override;
  rins_io::UnitCommands& unit_commands() override;
  std::string description() const override;
  std::string unit_link_description() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::run
