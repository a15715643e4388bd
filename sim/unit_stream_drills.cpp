#include "sim/unit_stream_drills.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <string>

#include "core/error.hpp"
#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/messages.hpp"

namespace hilt::sim {
namespace {

constexpr std::size_t kHeader = 4, kCrc = 2;

void check(const std::optional<double>& at_s, const char* option) {
  if (at_s && !(*at_s >= 0 && std::isfinite(*at_s)))
    throw InputError(std::string(option) + ": must be a rig time >= 0 s");
}
void check_duration(double s, const char* option) {
  if (!(s >= 0 && s <= 3600))
    throw InputError(std::string(option) + ": must be within [0, 3600] s");
}

// A complete frame with a valid CRC at data[0, size)? Its size, else 0.
std::size_t valid_frame_at(const std::uint8_t* data, std::size_t size) noexcept {
  if (size < kHeader + kCrc || data[0] != rins_io::kSync0 || data[1] != rins_io::kSync1) return 0;
  const std::size_t n = kHeader + data[3] + kCrc;
  if (n > size) return 0;
  const std::uint16_t crc = rins_io::crc16_ccitt_false({data + 2, n - 2 - kCrc});
  const std::uint16_t got = static_cast<std::uint16_t>(data[n - 2] | data[n - 1] << 8);
  return crc == got ? n : 0;
}

}  // namespace

void UnitStreamDrills::validate() const {
  check(line_drop_at_s, "--unit-line-drop-at");
  check(restart_at_s, "--unit-restart-at");
  check(garbage_at_s, "--unit-garbage-at");
  check(nav_invalid_at_s, "--unit-nav-invalid-at");
  check_duration(line_down_s, "--unit-line-down-s");
  check_duration(boot_s, "--unit-boot-time");
  check_duration(align_s, "--unit-align-s");
  check_duration(nav_invalid_s, "--unit-nav-invalid-s");
  if (garbage_bytes < 1 || garbage_bytes > 1 << 20)
    throw InputError("--unit-garbage-bytes: must be within 1..1048576");
}

UnitStreamDrillFilter::UnitStreamDrillFilter(UnitStreamDrills drills, std::uint32_t counter_start,
                                             std::uint64_t seed)
    : drills_(drills), counter_start_(counter_start), rng_(seed ^ 0x5eed'd1e5ull) {
  drills_.validate();
}

bool UnitStreamDrillFilter::line_up(double rig_s) const noexcept {
  if (!drills_.line_drop_at_s) return true;
  return rig_s < *drills_.line_drop_at_s || rig_s >= *drills_.line_drop_at_s + drills_.line_down_s;
}

void UnitStreamDrillFilter::apply(std::span<const std::uint8_t> in,
                                  std::vector<std::uint8_t>& out) {
  std::size_t i = 0;
  while (i < in.size()) {
    const std::size_t n = valid_frame_at(in.data() + i, in.size() - i);
    if (n == 0) {
      out.push_back(in[i++]);  // not a frame of ours to rewrite (a link bit error): as it is
      continue;
    }
    rewrite(in.subspan(i, n), out);
    i += n;
  }
}

void UnitStreamDrillFilter::append_garbage(std::vector<std::uint8_t>& out) {
  for (int k = 0; k < drills_.garbage_bytes; ++k) {
    if (k % 8 == 0 && k + 1 < drills_.garbage_bytes) {  // a false sync, then a random length
      out.push_back(rins_io::kSync0);
      out.push_back(rins_io::kSync1);
      ++k;
      continue;
    }
    out.push_back(static_cast<std::uint8_t>(rng_.next()));
  }
}

void UnitStreamDrillFilter::rewrite(std::span<const std::uint8_t> frame,
                                    std::vector<std::uint8_t>& out) {
  const std::uint8_t id = frame[2];
  const auto payload = frame.subspan(kHeader, frame.size() - kHeader - kCrc);
  const bool nav = id == static_cast<std::uint8_t>(rins_io::MessageId::kNav) &&
                   payload.size() == rins_io::kNavPayloadBytes;
  const bool imu =
      id == static_cast<std::uint8_t>(rins_io::MessageId::kImu) && payload.size() == 52;
  if (!nav && !imu) {  // an ACK: the booting unit answers nothing
    if (!booting_) out.insert(out.end(), frame.begin(), frame.end());
    return;
  }
  const std::uint32_t world_counter = rins_io::get_le<std::uint32_t>(payload.data());
  // Rig time of the frame's cycle end (world.hpp: cycle j ends at (j+1)T).
  const double t = (static_cast<double>(world_counter - counter_start_) + 1) / rins_io::kNavRateHz;
  if (drills_.garbage_at_s && !garbage_sent_ && t >= *drills_.garbage_at_s) {
    garbage_sent_ = true;
    spdlog::info("sim unit: {} bytes of garbage at {:.3f} s of rig time", drills_.garbage_bytes, t);
    append_garbage(out);
  }
  payload_.assign(payload.begin(), payload.end());
  bool changed = false;
  if (drills_.restart_at_s && t >= *drills_.restart_at_s) {
    const double since = t - *drills_.restart_at_s;
    booting_ = since < drills_.boot_s;
    if (booting_) return;  // silent
    if (!restarted_) {
      restarted_ = true;
      restart_counter_ = world_counter;
      spdlog::info("sim unit: restarted at {:.3f} s of rig time (counter {} then 0)",
                   *drills_.restart_at_s, world_counter - 1);
    }
    rins_io::put_le<std::uint32_t>(payload_.data(), world_counter - restart_counter_);
    if (nav && since < drills_.boot_s + drills_.align_s) payload_[4] &= ~rins_io::kStatusNavValid;
    changed = true;
  }
  if (nav && drills_.nav_invalid_at_s && t >= *drills_.nav_invalid_at_s &&
      t < *drills_.nav_invalid_at_s + drills_.nav_invalid_s) {
    payload_[4] &= ~rins_io::kStatusNavValid;
    changed = true;
  }
  if (!changed) {
    out.insert(out.end(), frame.begin(), frame.end());
    return;
  }
  rins_io::append_frame(id, payload_, out);
}

}  // namespace hilt::sim
