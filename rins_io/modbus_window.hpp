#pragma once
// One RINS-MB-1 record window (registers 200..: the first record's counter (u32, high word
// first), the record count n, the FIFO's overflow count, then n records) judged against what the
// unit link acknowledged, and its records re-framed as RINS-SER-1 frames. Pure: no Modbus here
// (modbus_unit_link.cpp polls and acts on the verdict; docs/rins-link.md).
#include <cstdint>
#include <span>
#include <vector>

namespace hilt::rins_io::mb1 {

// An earlier request's reply is refused this many times in a row; then the unit really went back
// (a new stream).
inline constexpr int kStaleBeforeNewStream = 3;

// What the link has taken from the unit so far.
struct WindowState {
  std::uint32_t ack = 0;            // counter of the last record delivered (and acknowledged)
  std::uint16_t last_overflow = 0;  // the overflow count of the last window delivered
  int stale_in_a_row = 0;           // windows refused as stale since the last delivered one
};

enum class WindowKind {
  kOutOfStep,       // more records than this unit's window holds: not a reply to this request
  kEmpty,           // no new record
  kStale,           // starts at or before `ack`: an earlier request's reply, refused
  kNext,            // starts just after `ack`: delivered
  kOverflow,        // a gap the overflow count explains (`lost` records): delivered
  kJump,            // a gap it does not explain (a restart, or a new stream): delivered
  kStaleNewStream,  // stale kStaleBeforeNewStream times in a row: a new stream, delivered
};

struct WindowVerdict {
  WindowKind kind = WindowKind::kOutOfStep;
  std::uint32_t first = 0;      // the first record's counter
  int records = 0;              // n
  std::uint16_t overflow = 0;   // the unit's overflow count
  std::uint32_t gap = 0;        // kOverflow, kJump: counters skipped after `ack`
  std::uint16_t discarded = 0;  // overflow - last_overflow (mod 2^16)
  bool delivers() const noexcept {
    return kind == WindowKind::kNext || kind == WindowKind::kOverflow ||
           kind == WindowKind::kJump || kind == WindowKind::kStaleNewStream;
  }
};

// `window` is what the poll read (at least the header); `record_registers` is 42 or 68 (register
// 2, checked when the link opened). Never throws.
WindowVerdict judge_window(std::span<const std::uint16_t> window, int record_registers,
                           const WindowState& state) noexcept;

// The state once a verdict that delivers() has been delivered; a stale one counts in a row.
WindowState after(const WindowState& state, const WindowVerdict& verdict) noexcept;

// The verdict's records as RINS-SER-1 frames appended to `out`: a NAV frame each (the record's
// first 84 bytes, high byte first), then an IMU frame (the next 52) for 68-register records.
void append_window_frames(std::span<const std::uint16_t> window, int record_registers,
                          const WindowVerdict& verdict, std::vector<std::uint8_t>& out);

}  // namespace hilt::rins_io::mb1
