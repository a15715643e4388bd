#pragma once
// The simulated table as an ACUTROL3000 controller speaking ACL (docs/turntable.md "Simulated ACL
// controller"), on a sim::TurntableModel: over TCP (127.0.0.1, the controller's port 9878 by
// default in `hilt sim`) or on a serial line (a pty's master). Replies framed `prefixed` (int32
// error code and uint32 length, little-endian, then the text) or `line` (text and LF).
//
// The same physics and drills as the Modbus server (TurntableServer): a 10 ms scan, the
// profiler's "profile complete" bit (A<n>DYN 8) as soon as the profile ends while the read-back
// still rings down, late replies, commands executed whose replies are lost, an interlock fault
// at rig time S, a controller restart (lockout off, every axis Off and unservoed, connections
// reset, silent for reboot_s).
//
// Threading as TurntableServer: its own thread, the model only inside the owner's ModelAccess.
#include <array>
#include <atomic>
#include <memory>
#include <string>

#include "turntable/acl_config.hpp"
#include "turntable/sim/controller_drills.hpp"
#include "turntable/sim/turntable_server.hpp"

namespace hilt::turntable_sim {

struct AclServerOptions {
  std::string address = "127.0.0.1";
  int port = 0;  // 0: an ephemeral port (see port())
  turntable::AclFraming framing = turntable::AclFraming::kPrefixed;
  bool mode_words = false;   // :Mode? answers "Position" instead of "P"
  bool range_pm180 = false;  // positions read in (-180, 180] instead of [0, 360)
  int decimals = 5;          // of every number read
  int fault_axis = 3;        // the interlock drill's axis (1..3)
  std::string idn = "hilt sim,ACUTROL3000 (simulated),0,hilt-acl-1";
  // The factory rate limit per axis 1..3 that :Limit:Absolute? reports and the profiler honours
  // (0: the model's).
  std::array<double, 3> factory_rate_dps{};
  ControllerDrills drills;
};

class AclServer {
 public:
  AclServer(ModelAccess access, AclServerOptions options = {});
  ~AclServer();
  AclServer(const AclServer&) = delete;
  AclServer& operator=(const AclServer&) = delete;

  void start_tcp();           // throws hilt::Error naming address:port
  void start_serial(int fd);  // not owned; must outlive stop()
  void stop() noexcept;
  int port() const noexcept;

  // Inspection (tests): the mode letter (O, P, R), servoed and faulted per axis 1..3, lockout.
  struct AxisView {
    char mode = 'O';
    bool servoed = false;
    bool faulted = false;
  };
  std::array<AxisView, 3> axes() const;
  bool lockout() const;
  std::uint64_t requests() const noexcept;
  std::uint64_t reboots() const noexcept;
  // Fault injection: a hardware interlock trip of axis 1..3 with this text in the error queue.
  void trip(int axis, const std::string& text);
  // Another host takes the table (foreign-master tests): lockout on, axis servoed in this mode.
  void take_as_foreign_host(char mode);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::turntable_sim
