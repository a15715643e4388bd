#include "turntable/faults.hpp"

namespace hilt::turntable {

std::string fault_description(const TurntableStatus& status) {
  if (status.emergency_stop) return "emergency stop active";
  if (!status.fault && status.remote_lost)
    return "remote control lost (the controller no longer reports it enabled: rebooted, or "
           "switched to local)";
  if (!status.fault) return "";
  std::string text = "controller fault";
  if (status.fault_code != 0) text += " " + std::to_string(status.fault_code);
  if (!status.fault_name.empty()) text += " (" + status.fault_name + ")";
  return text;
}

void check_no_fault(const TurntableStatus& status, std::string_view during) {
  const std::string fault = fault_description(status);
  if (!fault.empty()) throw FaultError(std::string(during) + ": " + fault);
}

}  // namespace hilt::turntable
