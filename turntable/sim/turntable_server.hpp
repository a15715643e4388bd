#pragma once
// The simulated table as Modbus hardware: a Modbus TCP (or RTU) server with the TT-MB-1 map and
// behaviour on a sim::TurntableModel. Used by `hilt sim` (model time = wall clock x time scale)
// and by the tests (ephemeral port on 127.0.0.1).
//
// Behaviour (docs/turntable.md): status and axis registers follow the model; targets out of the
// table's limits answer exception 3, unknown addresses (and writes to read-only registers)
// exception 2; commands 1..5; the watchdog stops all axes, disables remote control and latches
// fault 7 when the heartbeat has not changed for 1 s of wall time while enabled. Faults can be
// injected: emergency stop, following error, amplifier fault, slow and dropped responses; and the
// drills of ControllerDrills (scan cycle, settling, late and lost replies, busy, reboots).
//
// Threading: the server runs on its own thread and touches the model only inside the owner's
// ModelAccess (in `hilt sim`: sim::SharedWorld::with_world, time = the world's now()). With the
// convenience constructor the server guards the model with model_mutex(), which the owner holds
// when it reads the model from elsewhere.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "turntable/register_map.hpp"
#include "turntable/sim/controller_drills.hpp"

namespace hilt::sim {
class TurntableModel;
}

namespace hilt::turntable_sim {

struct TurntableServerOptions {
  std::string address = "127.0.0.1";  // TCP: bind address (loopback unless told otherwise)
  int port = 0;                       // TCP: 0 = an ephemeral port (see port())
  turntable::WordOrder word_order = turntable::WordOrder::kABCD;
  int unit_id = 1;          // RTU: the address it answers (TCP ignores the unit id)
  double watchdog_s = 1.0;  // wall time without a heartbeat change before fault 7
  int firmware_version = 0x0100;
  ControllerDrills drills;  // how a real controller misbehaves; defaults: not at all
};

// Runs the given function with exclusive access to the model and the model's present time.
using ModelFunction = std::function<void(sim::TurntableModel& model, double t_s)>;
using ModelAccess = std::function<void(const ModelFunction&)>;

class TurntableServer {
 public:
  TurntableServer(ModelAccess access, TurntableServerOptions options = {});
  // A model owned by the caller, its time from `model_time_s`, guarded by model_mutex().
  TurntableServer(sim::TurntableModel& model, std::function<double()> model_time_s,
                  TurntableServerOptions options = {});
  ~TurntableServer();  // stop()
  TurntableServer(const TurntableServer&) = delete;
  TurntableServer& operator=(const TurntableServer&) = delete;

  // Binds and listens (Modbus TCP) and starts serving; throws hilt::Error naming address:port.
  void start_tcp();
  // Serves Modbus RTU on an open serial/pty file descriptor (not owned; must outlive stop()).
  void start_rtu(int fd);
  // Closes every connection and joins the server thread. Idempotent, never throws.
  void stop() noexcept;
  int port() const noexcept;  // TCP port actually bound

  std::mutex& model_mutex() noexcept;  // convenience constructor only

  // Fault injection. An emergency stop, following error or amplifier fault stops all axes,
  // disables remote control and latches its fault code until cleared (command 4); the emergency
  // stop cannot be cleared while active.
  void set_emergency_stop(bool active);
  void inject_following_error(int axis);
  void inject_amplifier_fault();
  void set_response_delay(double delay_s);  // answer every request this late (wall time)
  void set_drop_responses(bool drop);       // read requests but never answer them
  // Replaces the drills of the options while serving (a test that sets up the table first).
  void set_drills_for_test(const ControllerDrills& drills);

  // Inspection (tests, `hilt sim` status line).
  std::vector<std::uint16_t> registers() const;   // holding registers 0..kRegisterCount-1
  std::uint64_t write_requests() const noexcept;  // accepted or refused
  std::uint64_t requests() const noexcept;
  std::uint64_t executes() const noexcept;  // execute commands carried out
  std::uint64_t reboots() const noexcept;   // drill reboots so far
  int fault_code() const;
  bool remote_enabled() const;

  static constexpr int kRegisterCount = 160;

 private:
  class Impl;
  std::mutex model_mutex_;  // before impl_: the convenience constructor's access locks it
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::turntable_sim
