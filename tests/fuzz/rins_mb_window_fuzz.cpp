// libFuzzer target: RINS-MB-1 record windows (registers 200..) as the unit link judges them
// (rins_io/modbus_window.hpp), driven directly on register arrays, a sequence of windows through
// the link's state. Input: byte 0 chooses the record size (bit 0: 42 or 68 registers) and the
// stale windows already refused in a row (bits 1-2, mod 3); bytes 1-4 the acknowledged counter
// and 5-6 the last overflow count (high byte first); then windows, each a register count (one
// byte; more than 125 are cut to 125) and that many registers (high byte first).
// What must hold, against a computation of the ICD's rules written here: the verdict's kind and
// figures, the state after it, and for a window that delivers: exactly its records as frames
// (NAV, and IMU for 68-register records) that the stream parser takes whole, with the registers'
// bytes as payloads.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "rins_io/modbus_window.hpp"
#include "rins_io/rins_mb1.hpp"
#include "rins_io/stream_parser.hpp"

namespace {

namespace mb1 = hilt::rins_io::mb1;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s\n", what);
    std::abort();
  }
}

struct Frames : hilt::rins_io::FrameHandler {
  std::vector<std::uint8_t> ids;
  std::vector<std::uint8_t> payloads;  // concatenated
  void on_frame(const hilt::rins_io::RawFrame& f) override {
    ids.push_back(f.id);
    payloads.insert(payloads.end(), f.payload.begin(), f.payload.end());
  }
};

// The ICD's rules, written again from docs/rins-link.md, for comparison.
mb1::WindowKind expected_kind(std::span<const std::uint16_t> w, int size, const mb1::WindowState& s,
                              std::uint32_t& gap_out) {
  gap_out = 0;
  if (w.size() < 4) return mb1::WindowKind::kOutOfStep;
  const std::uint32_t first = (static_cast<std::uint32_t>(w[0]) << 16) + w[1];
  const unsigned n = w[2];
  const unsigned per = size == 42 ? 2 : 1;  // (125 - 4) / size
  if (n > per || w.size() < 4 + n * static_cast<unsigned>(size)) return mb1::WindowKind::kOutOfStep;
  if (n == 0) return mb1::WindowKind::kEmpty;
  const std::uint32_t ahead = first - s.ack - 1;  // mod 2^32
  if (ahead >= 0x80000000u)                       // behind
    return s.stale_in_a_row >= 2 ? mb1::WindowKind::kStaleNewStream : mb1::WindowKind::kStale;
  if (ahead == 0) return mb1::WindowKind::kNext;
  gap_out = ahead;
  const unsigned discarded = (w[3] + 0x10000u - s.last_overflow) & 0xFFFFu;
  return discarded >= ahead ? mb1::WindowKind::kOverflow : mb1::WindowKind::kJump;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 7) return 0;
  const int record = (data[0] & 1) ? mb1::kNavImuRecord : mb1::kNavRecord;
  mb1::WindowState state;
  state.stale_in_a_row = ((data[0] >> 1) & 3) % 3;
  state.ack = (std::uint32_t{data[1]} << 24) | (std::uint32_t{data[2]} << 16) |
              (std::uint32_t{data[3]} << 8) | data[4];
  state.last_overflow = static_cast<std::uint16_t>((data[5] << 8) | data[6]);
  std::size_t at = 7;
  std::uint64_t records_delivered = 0, frames_seen = 0;
  while (at < size) {
    const std::size_t count = std::min<std::size_t>(data[at++], mb1::kMaxWindowRegisters);
    std::vector<std::uint16_t> window;
    for (std::size_t i = 0; i < count && at + 1 < size; ++i, at += 2)
      window.push_back(static_cast<std::uint16_t>((data[at] << 8) | data[at + 1]));

    std::uint32_t gap = 0;
    const mb1::WindowKind want = expected_kind(window, record, state, gap);
    const mb1::WindowVerdict v = mb1::judge_window(window, record, state);
    check(v.kind == want, "the verdict's kind differs from the ICD's rules");
    if (v.kind != mb1::WindowKind::kOutOfStep) {
      check(v.first == ((std::uint32_t{window[0]} << 16) | window[1]), "first counter");
      check(v.records == window[2] && v.overflow == window[3], "record and overflow counts");
    }
    if (v.kind == mb1::WindowKind::kOverflow || v.kind == mb1::WindowKind::kJump)
      check(v.gap == gap, "the gap");
    if (v.kind == mb1::WindowKind::kOverflow) check(v.discarded >= v.gap, "lost > discarded");

    const mb1::WindowState next = mb1::after(state, v);
    std::vector<std::uint8_t> bytes;
    mb1::append_window_frames(window, record, v, bytes);
    if (v.delivers()) {
      check(next.ack == v.first + static_cast<std::uint32_t>(v.records) - 1, "ack after delivery");
      check(next.last_overflow == v.overflow && next.stale_in_a_row == 0, "state after delivery");
      // One parser for the process (its 64 KiB buffer is not cleared per window): its counters'
      // growth is this window's.
      static Frames frames;
      static hilt::rins_io::StreamParser parser(frames);
      frames.ids.clear();
      frames.payloads.clear();
      const hilt::rins_io::LinkStats before = parser.stats();
      parser.feed(bytes);
      parser.finish();
      const std::size_t per_record = record == mb1::kNavImuRecord ? 2 : 1;
      check(frames.ids.size() == per_record * static_cast<std::size_t>(v.records), "frame count");
      check(parser.stats().bytes_skipped == before.bytes_skipped &&
                parser.stats().crc_errors == before.crc_errors,
            "re-framed bytes the parser does not take whole");
      // The payloads are the records' registers, high byte first (NAV 42, IMU 26 registers).
      std::size_t p = 0;
      for (int r = 0; r < v.records; ++r) {
        const std::size_t base = 4 + static_cast<std::size_t>(r * record);
        const int registers = record == mb1::kNavImuRecord ? 68 : 42;
        for (int k = 0; k < registers; ++k, p += 2) {
          check(frames.payloads[p] == window[base + k] >> 8 &&
                    frames.payloads[p + 1] == (window[base + k] & 0xFF),
                "a payload byte is not its register's");
        }
      }
      for (std::size_t f = 0; f < frames.ids.size(); ++f)
        check(frames.ids[f] == (per_record == 2 && f % 2 == 1 ? 0x02 : 0x01), "frame ids");
      records_delivered += static_cast<std::uint64_t>(v.records);
      frames_seen += frames.ids.size();
    } else {
      check(bytes.empty(), "frames from a window that delivers nothing");
      check(next.ack == state.ack && next.last_overflow == state.last_overflow,
            "a window that delivers nothing moved the acknowledgement");
      check(
          next.stale_in_a_row == state.stale_in_a_row + (v.kind == mb1::WindowKind::kStale ? 1 : 0),
          "stale count");
    }
    state = next;
  }
  check(frames_seen == records_delivered * (record == mb1::kNavImuRecord ? 2u : 1u), "totals");
  return 0;
}
