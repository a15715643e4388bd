#include "rins_io/modbus_window.hpp"

#include "rins_io/codec.hpp"
#include "rins_io/rins_mb1.hpp"

namespace hilt::rins_io::mb1 {
namespace {

// Registers to bytes, high byte first (ICD RINS-MB-1, Byte order).
void append_bytes(const std::uint16_t* regs, std::size_t bytes, std::vector<std::uint8_t>& out) {
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::uint16_t r = regs[i / 2];
    out.push_back(static_cast<std::uint8_t>(i % 2 == 0 ? r >> 8 : r & 0xFF));
  }
}

}  // namespace

WindowVerdict judge_window(std::span<const std::uint16_t> window, int record_registers,
                           const WindowState& state) noexcept {
  WindowVerdict v;
  if (window.size() < static_cast<std::size_t>(kWindowHeader)) return v;
  v.first = (std::uint32_t{window[0]} << 16) | window[1];
  v.records = window[2];
  v.overflow = window[3];
  v.discarded = static_cast<std::uint16_t>(v.overflow - state.last_overflow);
  const int per_window = records_per_window(record_registers);
  if ((record_registers != kNavRecord && record_registers != kNavImuRecord) ||
      v.records > per_window ||
      window.size() < static_cast<std::size_t>(kWindowHeader + v.records * record_registers))
    return v;  // kOutOfStep
  if (v.records == 0) {
    v.kind = WindowKind::kEmpty;
    return v;
  }
  const auto gap = static_cast<std::int32_t>(v.first - (state.ack + 1));
  if (gap < 0) {
    v.kind = state.stale_in_a_row + 1 < kStaleBeforeNewStream ? WindowKind::kStale
                                                              : WindowKind::kStaleNewStream;
  } else if (gap == 0) {
    v.kind = WindowKind::kNext;
  } else {
    // The FIFO discards its oldest first: records delivered but not yet acknowledged (the last
    // window) may be among them, so `discarded` may exceed the records lost by those.
    v.gap = static_cast<std::uint32_t>(gap);
    v.kind = v.discarded >= v.gap ? WindowKind::kOverflow : WindowKind::kJump;
  }
  return v;
}

WindowState after(const WindowState& state, const WindowVerdict& verdict) noexcept {
  WindowState next = state;
  if (verdict.kind == WindowKind::kStale) ++next.stale_in_a_row;
  if (!verdict.delivers()) return next;
  next.ack = verdict.first + static_cast<std::uint32_t>(verdict.records) - 1;
  next.last_overflow = verdict.overflow;
  next.stale_in_a_row = 0;
  return next;
}

void append_window_frames(std::span<const std::uint16_t> window, int record_registers,
                          const WindowVerdict& verdict, std::vector<std::uint8_t>& out) {
  if (!verdict.delivers() ||
      window.size() < static_cast<std::size_t>(kWindowHeader + verdict.records * record_registers))
    return;
  std::vector<std::uint8_t> payload;
  for (int i = 0; i < verdict.records; ++i) {
    const std::uint16_t* record =
        window.data() + kWindowHeader + static_cast<std::ptrdiff_t>(i) * record_registers;
    payload.clear();
    append_bytes(record, kNavPayloadBytes, payload);
    append_frame(static_cast<std::uint8_t>(MessageId::kNav), payload, out);
    if (record_registers == kNavImuRecord) {
      payload.clear();
      append_bytes(record + kNavPayloadBytes / 2, kImuPayloadBytes, payload);
      append_frame(static_cast<std::uint8_t>(MessageId::kImu), payload, out);
    }
  }
}

}  // namespace hilt::rins_io::mb1
