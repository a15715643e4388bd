#pragma once
// Messages of ICD RINS-SER-1 as plain structs: what the wire carries, in the ICD's units.
#include <array>
#include <cstdint>
#include <string_view>
#include <variant>

namespace hilt::rins_io {

inline constexpr std::uint8_t kSync0 = 0xAA;
inline constexpr std::uint8_t kSync1 = 0x55;
inline constexpr std::size_t kHeaderBytes = 4;  // sync, sync, id, length
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kMaxFrameBytes = kHeaderBytes + 255 + kCrcBytes;
inline constexpr double kNavRateHz = 200.0;
inline constexpr std::size_t kNavPayloadBytes = 84;  // NAV (0x01)
inline constexpr std::size_t kImuPayloadBytes = 52;  // IMU (0x02)
inline constexpr std::uint32_t kEncoderCountsPerRev = 1u << 26;

enum class MessageId : std::uint8_t {
  kNav = 0x01,
  kImu = 0x02,
  kAck = 0x81,
  kSetScheme = 0x10,
  kStartScheme = 0x11,
  kStop = 0x12,
  kSetCompensation = 0x13,
  kNavReset = 0x14,
};
std::string_view message_name(std::uint8_t id) noexcept;

// NAV status word bits.
inline constexpr std::uint16_t kStatusNavValid = 1u << 0;
inline constexpr std::uint16_t kStatusGimbalsMoving = 1u << 1;
inline constexpr int kStatusStepShift = 8;
inline constexpr std::uint16_t kStatusStepMask = 0x0F00;
inline constexpr std::uint16_t kStatusFault = 1u << 15;

struct NavFrame {  // 0x01, 84 bytes
  std::uint32_t counter = 0;
  std::uint16_t status = 0;
  double heading_deg = 0, pitch_deg = 0, roll_deg = 0;
  double vel_east_mps = 0, vel_north_mps = 0, vel_up_mps = 0;
  double lat_deg = 0, lon_deg = 0;
  float height_m = 0;
  std::uint32_t inner_counts = 0, outer_counts = 0;

  int scheme_step() const noexcept { return (status & kStatusStepMask) >> kStatusStepShift; }
  bool operator==(const NavFrame&) const = default;
};

struct ImuFrame {  // 0x02, 52 bytes
  std::uint32_t counter = 0;
  std::array<double, 3> dtheta_rad{};  // gyro delta angles over the cycle, IMU frame
  std::array<double, 3> dv_mps{};      // accelerometer delta velocities over the cycle, IMU frame
  bool operator==(const ImuFrame&) const = default;
};

enum class AckResult : std::uint8_t {
  kOk = 0,
  kBadLength = 1,
  kOutOfRange = 2,
  kBusy = 3,
  kUnknownCommand = 4,
};
std::string_view ack_result_text(AckResult result) noexcept;

struct Ack {  // 0x81, 2 bytes
  std::uint8_t command_id = 0;
  AckResult result = AckResult::kOk;
  bool operator==(const Ack&) const = default;
};

struct SetScheme {                 // 0x10, 16 bytes
  float inner_rate_dps = 6.0f;     // 0.1 .. 60
  std::uint16_t inner_cycles = 4;  // 1 .. 100
  float outer_rate_dps = 30.0f;    // 1 .. 60
  float outer_angle_deg = 180.0f;  // 1 .. 360
  bool operator==(const SetScheme&) const = default;
};
struct StartScheme {  // 0x11, no payload
  bool operator==(const StartScheme&) const = default;
};
struct Stop {  // 0x12, no payload
  bool operator==(const Stop&) const = default;
};
struct SetCompensation {  // 0x13, 16 bytes; each within +-10 ms
  double encoder_delay_s = 0;
  double accel_delay_s = 0;
  bool operator==(const SetCompensation&) const = default;
};
struct NavReset {  // 0x14, 20 bytes
  double lat_deg = 0, lon_deg = 0;
  float height_m = 0;
  bool operator==(const NavReset&) const = default;
};

using Command = std::variant<SetScheme, StartScheme, Stop, SetCompensation, NavReset>;
using Message =
    std::variant<NavFrame, ImuFrame, Ack, SetScheme, StartScheme, Stop, SetCompensation, NavReset>;

// Value ranges the unit accepts (ICD command table); the unit answers kOutOfRange outside them.
inline constexpr double kMinInnerRateDps = 0.1, kMaxInnerRateDps = 60.0;
inline constexpr int kMinInnerCycles = 1, kMaxInnerCycles = 100;
inline constexpr double kMinOuterRateDps = 1.0, kMaxOuterRateDps = 60.0;
inline constexpr double kMinOuterAngleDeg = 1.0, kMaxOuterAngleDeg = 360.0;
inline constexpr double kMaxCompensationS = 0.010;

}  // namespace hilt::rins_io
