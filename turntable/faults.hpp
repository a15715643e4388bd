#pragma once
// The one fault check and its one wording, for every caller that reads a TurntableStatus (the
// wait for a move, `hilt turntable`'s live loop, the procedures' engine, enable):
//   "emergency stop active"
//   "controller fault 7 (watchdog expired)"   (the station map's text for the code, when it has
//   one)
//   "remote control lost (...)"   (hilt had it, the controller no longer reports it)
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

// The table reports a fault or an emergency stop.
class FaultError : public Error {
 public:
  using Error::Error;
};

// The wording above; "" when the status shows neither (an emergency stop is named first: it also
// latches a fault).
std::string fault_description(const TurntableStatus& status);

// Throws FaultError("<during>: <fault_description>") when the status shows a fault, an
// emergency stop or lost remote control.
void check_no_fault(const TurntableStatus& status, std::string_view during);

}  // namespace hilt::turntable
