#pragma once
// The Turntable over ACL, the text command language of ACUTROL3000 controllers, on TCP or a
// serial line (AclLink: one request, one reply). docs/turntable.md "ACL driver".
//
// connect(): *IDN? (the identity, recorded with the run) and the factory limits
// (:Limit:Absolute? n). enable(): refuses when another host appears to drive the table (lockout on
// and an axis servoed), then lockout on, error queue cleared, every axis Off and servoed
// (:Interlock:Close n), and the keeper started. Moves: :Mode:Position n;:Demand:Position n,deg
// (rate: :Mode:Rate n;:Demand:Rate n,dps); done when the profiler's bit and hilt's window over a
// dwell both hold (done_rule). status(): one message reads *STB?, positions, rates, profiler
// bits, modes, interlocks and the lockout; a fault reads the error queue and carries the
// controller's text. disable(): every axis Off, interlocks open (once at rest), lockout off.
// Thread-safe: one mutex around the link.
#include <memory>

#include "turntable/acl_config.hpp"
#include "turntable/turntable.hpp"

namespace hilt::turntable {

class AclTurntable final : public Turntable {
 public:
  explicit AclTurntable(AclOptions options);
  ~AclTurntable() override;  // disable() when still enabled; never throws
  AclTurntable(const AclTurntable&) = delete;
  AclTurntable& operator=(const AclTurntable&) = delete;

  void connect() override;
  Identity identify() override;
  void enable() override;
  void disable() noexcept override;
  void move_to(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) override;
  void move_axes(const std::array<double, kAxisCount>& positions_deg,
                 const std::array<double, kAxisCount>& max_rate_dps,
                 const std::array<double, kAxisCount>& accel_dps2) override;
  void set_rate(Axis axis, double rate_dps, double accel_dps2) override;
  void stop_all() noexcept override;
  void clear_fault() override;
  TurntableStatus status() override;
  InPositionRule done_rule(const InPositionRule& requested) const override;
  std::optional<StationLimits> controller_limits() override;

  // Every axis Off, interlocks open, lockout off, whether or not this process enabled the table
  // (`hilt turntable stop` on a table a dead process left moving).
  void safe_stop_now() noexcept;

  const AclOptions& options() const noexcept;
  bool enabled() const noexcept;
  std::string idn() const;  // "" before connect()

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::turntable
