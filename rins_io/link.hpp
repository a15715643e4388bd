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
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace hilt::rins {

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

// Something a link noticed at a place in the stream it delivered (the Modbus unit link: a unit
// restart); byte_offset counts the bytes read_some() had returned before it.
struct LinkEvent {
  std::uint64_t byte_offset = 0;
  std::string kind;    // "unit_restart", "counter_jump", "fifo_overflow", "link_lost", ...
  std::string detail;  // for people: "boot id 0x1234 -> 0x9abc, counter 1399 then 70000"
};

// What a link counts itself, beyond the bytes (the stream parser counts those): polls, retries,
// records the unit's FIFO discarded... The byte-stream links (serial, TCP) report only a lost
// line: "link_lost" and "link_restored" events and a "reconnects" counter, empty until then. The
// capture sidecar records it ("link_stats", "link_events").
struct LinkReport {
  std::vector<std::pair<std::string, std::uint64_t>> counters;
  std::vector<LinkEvent> events;
};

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
  virtual LinkReport report() const { return {}; }
};

}  // namespace hilt::rins
