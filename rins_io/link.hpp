#pragma once
// The byte link to the unit: one small interface with a serial port (serial_link.hpp), a TCP
// client for a serial device server (tcp_link.hpp) and, in other libraries, in-process
// implementations (the simulated rig). Everything above it (the stream parser, the command
// client, the capture writer) sees only bytes and their reception time.
//
// Contract for implementations:
//  - read_some() waits at most `timeout` for at least one byte and returns what arrived (0 bytes
//    on timeout, never an error). It stamps the bytes with the steady clock at reception.
//  - A link that is lost (device unplugged, peer closed, I/O error) throws LinkError from
//    read_some()/write() with a message naming the link and the reason; it never hangs, never
//    returns 0 bytes forever on a dead link, and never crashes.
//  - write() sends all bytes or throws LinkError.
//  - close() is idempotent and noexcept; the destructor closes.
#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace hilt::rins_io {

using SteadyTime = std::chrono::steady_clock::time_point;

// A link that cannot be opened, or is lost while in use.
class LinkError : public Error {
 public:
  using Error::Error;
};

struct ReadResult {
  std::size_t size = 0;      // bytes placed at the start of the buffer; 0 on timeout
  SteadyTime received_at{};  // steady clock when they were received
};

// What a link (or the pump, for a unit restart it decides: link_pump.hpp) noticed at a place in the
// stream; the JSON of a capture sidecar spells the kind as to_string() gives it.
enum class LinkEventKind {
  kLinkLost,      // "link_lost": the line went away (serial, TCP)
  kLinkRestored,  // "link_restored": ... and came back
  kUnitRestart,   // "unit_restart": the unit began again (boot id, or its counters)
  kCounterJump,   // "counter_jump": a gap nothing explains (Modbus unit): a new stream
  kFifoOverflow,  // "fifo_overflow": records the unit's FIFO discarded (Modbus unit)
  kCommand,       // "command": a command the Modbus unit link wrote to the command block
  kCommandReply,  // "command_reply": ... and the unit's result
};
std::string_view to_string(LinkEventKind kind) noexcept;

// byte_offset counts the bytes read_some() had returned before it.
struct LinkEvent {
  std::uint64_t byte_offset = 0;
  LinkEventKind kind = LinkEventKind::kLinkLost;
  std::string detail;  // for people: "boot id 0x1234 -> 0x9abc, counter 1399 then 70000"
};

// What a link counts itself, beyond the bytes (the stream parser counts those): polls, retries,
// records the unit's FIFO discarded... (the capture sidecar's "link_stats").
using LinkCounters = std::vector<std::pair<std::string, std::uint64_t>>;
// Each counter of `now` less its value in `before` (a capture phase's share).
LinkCounters counted_since(const LinkCounters& before, const LinkCounters& now);

// A sidecar's record of the link: its counters and its events ("link_stats", "link_events").
struct LinkReport {
  LinkCounters counters;
  std::vector<LinkEvent> events;
};

class UnitCommands;  // unit_commands.hpp

class Link {
 public:
  virtual ~Link() = default;
  virtual ReadResult read_some(std::span<std::uint8_t> buffer,
                               std::chrono::milliseconds timeout) = 0;
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
  virtual void close() noexcept = 0;
  // The link spec it was opened with, e.g.
  // "serial:/dev/ttyUSB0?baud=460800&parity=none&stop=1&flow=none".
  virtual std::string description() const = 0;
  // Its counters so far. The byte-stream links (serial, TCP) count only "reconnects", and only
  // once the line was first lost (empty until then: the sidecar then has no link_stats).
  virtual LinkCounters counters() const { return {}; }
  // The events noticed since the last call, in stream order (LinkPump hands them on).
  virtual std::vector<LinkEvent> take_events() { return {}; }
  // A link with a command channel of its own (the Modbus unit's command block); nullptr when
  // commands are RINS-SER-1 frames written to the link (SerialCommands).
  virtual UnitCommands* command_channel() noexcept { return nullptr; }
};

}  // namespace hilt::rins_io
