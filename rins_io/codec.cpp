#include "rins_io/codec.hpp"

#include <array>
#include <cstring>

#include "rins_io/byte_order.hpp"

namespace hilt::rins_io {

void append_frame(std::uint8_t id, std::span<const std::uint8_t> payload,
                  std::vector<std::uint8_t>& out) {
  const std::size_t start = out.size();
  out.resize(start + kHeaderBytes + payload.size() + kCrcBytes);
  std::uint8_t* p = out.data() + start;
  p[0] = kSync0;
  p[1] = kSync1;
  p[2] = id;
  p[3] = static_cast<std::uint8_t>(payload.size());
  if (!payload.empty()) std::memcpy(p + 4, payload.data(), payload.size());
  const std::uint16_t crc = crc16_ccitt_false(std::span(p + 2, 2 + payload.size()));
  put_le(p + 4 + payload.size(), crc);
}

namespace {

template <std::size_t N>
struct Payload {
  std::array<std::uint8_t, N> bytes{};
  std::size_t at = 0;
  template <class T>
  Payload& put(T value) {
    put_le(bytes.data() + at, value);
    at += sizeof(T);
    return *this;
  }
};

template <std::size_t N>
void emit(MessageId id, const Payload<N>& payload, std::vector<std::uint8_t>& out) {
  append_frame(static_cast<std::uint8_t>(id), payload.bytes, out);
}

struct Reader {
  const std::uint8_t* p;
  template <class T>
  T get() {
    T value = get_le<T>(p);
    p += sizeof(T);
    return value;
  }
};

}  // namespace

void encode(const NavFrame& m, std::vector<std::uint8_t>& out) {
  Payload<kNavPayloadBytes> p;
  p.put(m.counter).put(m.status).put(std::uint16_t{0});
  p.put(m.heading_deg).put(m.pitch_deg).put(m.roll_deg);
  p.put(m.vel_east_mps).put(m.vel_north_mps).put(m.vel_up_mps);
  p.put(m.lat_deg).put(m.lon_deg).put(m.height_m);
  p.put(m.inner_counts).put(m.outer_counts);
  emit(MessageId::kNav, p, out);
}

void encode(const ImuFrame& m, std::vector<std::uint8_t>& out) {
  Payload<52> p;
  p.put(m.counter);
  for (double v : m.dtheta_rad) p.put(v);
  for (double v : m.dv_mps) p.put(v);
  emit(MessageId::kImu, p, out);
}

void encode(const Ack& m, std::vector<std::uint8_t>& out) {
  Payload<2> p;
  p.put(m.command_id).put(static_cast<std::uint8_t>(m.result));
  emit(MessageId::kAck, p, out);
}

void encode(const SetScheme& m, std::vector<std::uint8_t>& out) {
  Payload<16> p;
  p.put(m.inner_rate_dps).put(m.inner_cycles).put(std::uint16_t{0});
  p.put(m.outer_rate_dps).put(m.outer_angle_deg);
  emit(MessageId::kSetScheme, p, out);
}

void encode(const StartScheme&, std::vector<std::uint8_t>& out) {
  append_frame(static_cast<std::uint8_t>(MessageId::kStartScheme), {}, out);
}

void encode(const Stop&, std::vector<std::uint8_t>& out) {
  append_frame(static_cast<std::uint8_t>(MessageId::kStop), {}, out);
}

void encode(const SetCompensation& m, std::vector<std::uint8_t>& out) {
  Payload<16> p;
  p.put(m.encoder_delay_s).put(m.accel_delay_s);
  emit(MessageId::kSetCompensation, p, out);
}

void encode(const NavReset& m, std::vector<std::uint8_t>& out) {
  Payload<20> p;
  p.put(m.lat_deg).put(m.lon_deg).put(m.height_m);
  emit(MessageId::kNavReset, p, out);
}

void encode(const Message& m, std::vector<std::uint8_t>& out) {
  std::visit([&](const auto& message) { encode(message, out); }, m);
}

void encode(const Command& m, std::vector<std::uint8_t>& out) {
  std::visit([&](const auto& command) { encode(command, out); }, m);
}

namespace {
template <class M>
constexpr MessageId id_of() {
  if constexpr (std::is_same_v<M, NavFrame>) return MessageId::kNav;
  if constexpr (std::is_same_v<M, ImuFrame>) return MessageId::kImu;
  if constexpr (std::is_same_v<M, Ack>) return MessageId::kAck;
  if constexpr (std::is_same_v<M, SetScheme>) return MessageId::kSetScheme;
  if constexpr (std::is_same_v<M, StartScheme>) return MessageId::kStartScheme;
  if constexpr (std::is_same_v<M, Stop>) return MessageId::kStop;
  if constexpr (std::is_same_v<M, SetCompensation>) return MessageId::kSetCompensation;
  if constexpr (std::is_same_v<M, NavReset>) return MessageId::kNavReset;
}
}  // namespace

std::uint8_t message_id(const Message& m) noexcept {
  return std::visit(
      [](const auto& message) {
        return static_cast<std::uint8_t>(id_of<std::decay_t<decltype(message)>>());
      },
      m);
}

std::uint8_t message_id(const Command& m) noexcept {
  return std::visit(
      [](const auto& command) {
        return static_cast<std::uint8_t>(id_of<std::decay_t<decltype(command)>>());
      },
      m);
}

int payload_size(std::uint8_t id) noexcept {
  switch (static_cast<MessageId>(id)) {
    case MessageId::kNav:
      return static_cast<int>(kNavPayloadBytes);
    case MessageId::kImu:
      return 52;
    case MessageId::kAck:
      return 2;
    case MessageId::kSetScheme:
      return 16;
    case MessageId::kStartScheme:
      return 0;
    case MessageId::kStop:
      return 0;
    case MessageId::kSetCompensation:
      return 16;
    case MessageId::kNavReset:
      return 20;
  }
  return -1;
}

NavFrame decode_nav(std::span<const std::uint8_t, kNavPayloadBytes> payload) noexcept {
  Reader r{payload.data()};
  NavFrame m;
  m.counter = r.get<std::uint32_t>();
  m.status = r.get<std::uint16_t>();
  r.get<std::uint16_t>();
  m.heading_deg = r.get<double>();
  m.pitch_deg = r.get<double>();
  m.roll_deg = r.get<double>();
  m.vel_east_mps = r.get<double>();
  m.vel_north_mps = r.get<double>();
  m.vel_up_mps = r.get<double>();
  m.lat_deg = r.get<double>();
  m.lon_deg = r.get<double>();
  m.height_m = r.get<float>();
  m.inner_counts = r.get<std::uint32_t>();
  m.outer_counts = r.get<std::uint32_t>();
  return m;
}

DecodeStatus decode(std::uint8_t id, std::span<const std::uint8_t> payload, Message& out) noexcept {
  const int expected = payload_size(id);
  if (expected < 0) return DecodeStatus::kUnknownId;
  if (payload.size() != static_cast<std::size_t>(expected)) return DecodeStatus::kBadLength;
  Reader r{payload.data()};
  switch (static_cast<MessageId>(id)) {
    case MessageId::kNav:
      out = decode_nav(payload.first<kNavPayloadBytes>());
      break;
    case MessageId::kImu: {
      ImuFrame m;
      m.counter = r.get<std::uint32_t>();
      for (double& v : m.dtheta_rad) v = r.get<double>();
      for (double& v : m.dv_mps) v = r.get<double>();
      out = m;
      break;
    }
    case MessageId::kAck: {
      Ack m;
      m.command_id = r.get<std::uint8_t>();
      m.result = static_cast<AckResult>(r.get<std::uint8_t>());
      out = m;
      break;
    }
    case MessageId::kSetScheme: {
      SetScheme m;
      m.inner_rate_dps = r.get<float>();
      m.inner_cycles = r.get<std::uint16_t>();
      r.get<std::uint16_t>();
      m.outer_rate_dps = r.get<float>();
      m.outer_angle_deg = r.get<float>();
      out = m;
      break;
    }
    case MessageId::kStartScheme:
      out = StartScheme{};
      break;
    case MessageId::kStop:
      out = Stop{};
      break;
    case MessageId::kSetCompensation: {
      SetCompensation m;
      m.encoder_delay_s = r.get<double>();
      m.accel_delay_s = r.get<double>();
      out = m;
      break;
    }
    case MessageId::kNavReset: {
      NavReset m;
      m.lat_deg = r.get<double>();
      m.lon_deg = r.get<double>();
      m.height_m = r.get<float>();
      out = m;
      break;
    }
  }
  return DecodeStatus::kOk;
}

std::string_view message_name(std::uint8_t id) noexcept {
  switch (static_cast<MessageId>(id)) {
    case MessageId::kNav:
      return "NAV";
    case MessageId::kImu:
      return "IMU";
    case MessageId::kAck:
      return "ACK";
    case MessageId::kSetScheme:
      return "SET_SCHEME";
    case MessageId::kStartScheme:
      return "START_SCHEME";
    case MessageId::kStop:
      return "STOP";
    case MessageId::kSetCompensation:
      return "SET_COMPENSATION";
    case MessageId::kNavReset:
      return "NAV_RESET";
  }
  return "unknown";
}

std::string_view ack_result_text(AckResult result) noexcept {
  switch (result) {
    case AckResult::kOk:
      return "ok";
    case AckResult::kBadLength:
      return "bad length";
    case AckResult::kOutOfRange:
      return "value out of range";
    case AckResult::kBusy:
      return "busy (scheme running)";
    case AckResult::kUnknownCommand:
      return "unknown command";
  }
  return "unknown result code";
}

}  // namespace hilt::rins_io
