#pragma once
// The simulated unit's serial stream as separate hardware (`hilt sim`): a pseudo-terminal in raw
// mode, or one TCP host at a time on 127.0.0.1:PORT (a second host is refused: accepted and closed
// at once, as a device server with one connection does; the first keeps its stream).
// The unit's bytes wait in a bounded queue; when the host does not keep up (or no host is
// connected) the bytes beyond the bound are dropped and counted, as on a real serial line. The
// host's bytes go to a ByteSink (the world's command parser).
//
// Threading: none of its own; one loop calls send(), wait_for_io() and service() (see
// paced_world.hpp). The RINS-MB-1 Modbus server of the unit belongs beside it, with the same
// shape: options struct, description(), the fault drills as options.
#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "rins_io/byte_sink.hpp"

namespace hilt::sim {

struct UnitStreamOptions {
  enum class Transport { kPty, kTcp };
  Transport transport = Transport::kPty;
  int tcp_port = 0;         // kTcp: 0 picks a free port (description() tells which)
  std::string pty_symlink;  // kPty: also make this path a symlink to the device (removed at exit)
  // Rig seconds per wall second of the loop feeding it: the queue bound holds about 3.5 s of
  // *wall* time at any scale (a bound in bytes would let a host stall of 3.5/X s lose frames at X
  // times real time that the real link, at 1x, would have kept).
  double time_scale = 1.0;
};

class UnitStreamServer {
 public:
  static constexpr std::size_t kMaxQueuedBytes = 1 << 16;  // about 3.5 s of NAV frames at 1x
  static constexpr double kMaxQueueScale = 256;            // caps the queue at 16 MiB

  // Opens the pty or binds 127.0.0.1:PORT; throws hilt::Error naming what failed.
  explicit UnitStreamServer(const UnitStreamOptions& options);
  ~UnitStreamServer();
  UnitStreamServer(const UnitStreamServer&) = delete;
  UnitStreamServer& operator=(const UnitStreamServer&) = delete;

  // The pty's device path, or "tcp:127.0.0.1:PORT" (as socat prints it).
  const std::string& description() const noexcept;
  std::uint64_t dropped_bytes() const noexcept;
  std::size_t queued_bytes() const noexcept;

  // Queues the unit's bytes for the host; what does not fit under the bound is dropped.
  void send(std::span<const std::uint8_t> bytes);
  // Waits at most `timeout` for a connection, the host's bytes or room to write.
  void wait_for_io(std::chrono::milliseconds timeout);
  // Drill 9 (unit_stream_drills.hpp): the line lost and back. Down: a pty's master and slave are
  // closed (the host reads EIO, the device node goes, as a USB adapter unplugged); a TCP host's
  // connection is reset (RST) and the port refuses connections. Up: a new pty (its device name may
  // differ; the --pty-link symlink is pointed at it) or the port listens again. Bytes sent while
  // down are dropped and counted.
  void set_line_up(bool up);
  bool line_up() const noexcept;
  // Accepts a new host, passes what the host sent to `from_host`, writes what the host can take;
  // never blocks.
  void service(rins_io::ByteSink& from_host);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::sim
