#include "rins_io/modbus_unit_link.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <optional>
#include <thread>
#include <vector>

#include "modbus/client.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/modbus_command_block.hpp"
#include "rins_io/rins_mb1.hpp"

namespace hilt::rins_io {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kBootCheckPeriod = std::chrono::seconds(1);
constexpr auto kBusyRetry = std::chrono::milliseconds(50);
constexpr auto kReconnectPause = std::chrono::milliseconds(100);
constexpr int kStaleBeforeNewStream =
    3;  // the unit keeps answering older records: not a late reply

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::uint32_t u32(const std::uint16_t* r) { return (std::uint32_t{r[0]} << 16) | r[1]; }

// Registers to bytes, high byte first (ICD RINS-MB-1, Byte order).
void append_bytes(const std::uint16_t* regs, std::size_t bytes, std::vector<std::uint8_t>& out) {
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::uint16_t r = regs[i / 2];
    out.push_back(static_cast<std::uint8_t>(i % 2 == 0 ? r >> 8 : r & 0xFF));
  }
}

modbus::ClientOptions client_options(const ModbusSettings& s) {
  modbus::ClientOptions c;
  c.endpoint = s.endpoint;
  c.unit_id = s.unit_id;
  c.response_timeout_s = s.timeout_s;
  c.retries = 2;
  c.tcp_recovery = modbus::Recovery::kReconnect;
  // RTU: a late reply must not be taken for the next request's; a few characters of silence.
  c.drain_silence_s = 0.005;
  c.log_name = "unit";
  return c;
}

}  // namespace

struct ModbusUnitLink::Impl {
  explicit Impl(const ModbusSettings& s)
      : settings(s),
        spec(to_string(LinkSpec{s})),
        client(client_options(s)),
        commands(client, spec, [this](LinkEventKind kind, std::string detail) {
          note(kind, std::move(detail));
        }) {}

  ModbusSettings settings;
  std::string spec;
  modbus::Client client;
  ModbusUnitIdentity identity;
  ModbusUnitStats stats;
  int record_registers = mb1::kNavRecord;
  int per_window = 2;
  int window_registers = mb1::window_registers(mb1::kNavRecord);
  std::uint32_t ack = 0;  // counter of the last record delivered
  std::uint16_t last_overflow = 0;
  ModbusCommandBlock commands;    // the command handshake, on the same client
  std::vector<std::uint8_t> out;  // re-framed bytes not yet returned by read_some()
  std::size_t out_pos = 0;
  SteadyTime out_time{};
  std::uint64_t delivered = 0;    // bytes returned by read_some()
  std::vector<LinkEvent> events;  // not yet taken
  Clock::time_point next_poll{}, last_ok{}, next_boot_check{};
  std::optional<Clock::time_point> busy_since;
  bool check_boot = false;
  int stale_in_a_row = 0;
  bool closed = false;

  [[noreturn]] void fail(const std::string& what) const {
    if (client.closed_before_answer())
      throw LinkError("the unit's line " + spec +
                      " is in use by another host (the server closed each connection before "
                      "answering: one host at a time): " +
                      what);
    throw LinkError("Modbus unit on " + spec + ": " + what);
  }

  // A read for the handshake, with the client's retries; exception 6 (booting) is waited out.
  void read(const std::string& what, int address, int count, std::uint16_t* dest) {
    try {
      client.transact_through_busy(
          what, address,
          [&](modbus_t* c) { return modbus_read_registers(c, address, count, dest); }, kBusyForS,
          [&] { ++stats.busy_replies; });
    } catch (const modbus::ModbusError& e) {
      fail(e.what());
    }
  }

  void write(const std::string& what, int address, int count, const std::uint16_t* values) {
    try {
      client.transact(what, address, [&](modbus_t* c) {
        return modbus_write_registers(c, address, count, values);
      });
    } catch (const modbus::ModbusError& e) {
      fail(e.what());
    }
  }

  void read_identity() {
    std::uint16_t r[mb1::kIdentityCount] = {};
    read("read the unit's identity", mb1::kIcdRevision, mb1::kIdentityCount, r);
    identity.icd_revision = r[mb1::kIcdRevision];
    identity.rate_hz = r[mb1::kNavRate];
    identity.record_registers = r[mb1::kRecordSize];
    identity.fifo_depth = r[mb1::kFifoDepth];
    identity.serial_number.clear();
    for (int i = 0; i < 16; ++i) {
      const char c = static_cast<char>(i % 2 == 0 ? r[mb1::kSerialNumber + i / 2] >> 8
                                                  : r[mb1::kSerialNumber + i / 2] & 0xFF);
      if (c == '\0') break;
      identity.serial_number += c;
    }
    identity.firmware = r[mb1::kFirmware];
    identity.boot_id = r[mb1::kBootId];
  }

  void check_identity() {
    if (identity.icd_revision != mb1::kRevision)
      throw LinkError(fmt::format(
          "Modbus unit on {}: register {} (ICD revision) reads 0x{:04X}, expected 0x{:04X} "
          "(RINS-MB-1): not a unit hilt can read",
          spec, mb1::kIcdRevision, identity.icd_revision, mb1::kRevision));
    if (identity.record_registers != mb1::kNavRecord &&
        identity.record_registers != mb1::kNavImuRecord)
      throw LinkError(fmt::format(
          "Modbus unit on {}: register {} (record size) reads {} registers; RINS-MB-1 records are "
          "{} (NAV) or {} (NAV followed by IMU)",
          spec, mb1::kRecordSize, identity.record_registers, mb1::kNavRecord, mb1::kNavImuRecord));
    if (identity.rate_hz == 0 || identity.rate_hz > 1000)
      throw LinkError(fmt::format("Modbus unit on {}: register {} (navigation rate) reads {} Hz",
                                  spec, mb1::kNavRate, identity.rate_hz));
    record_registers = identity.record_registers;
    per_window = mb1::records_per_window(record_registers);
    window_registers = mb1::window_registers(record_registers);
    if (settings.endpoint.transport == modbus::Transport::kRtu) {
      const std::string problem = mb1::rtu_budget_problem(
          static_cast<unsigned>(settings.endpoint.baud), modbus_bits_per_byte(settings.endpoint),
          record_registers, identity.rate_hz);
      if (!problem.empty())
        throw InputError("Modbus unit on " + spec + " (record size " +
                         std::to_string(record_registers) + " registers, " +
                         std::to_string(identity.rate_hz) + " Hz): " + problem);
    }
  }

  // Where the stream starts: just before the oldest record in the FIFO (which is delivered).
  void start_stream() {
    std::uint16_t r[4] = {};
    read("read the FIFO state", mb1::kOldestCounter, 4, r);
    ack = u32(r) - 1;
    last_overflow = r[3];
  }

  void open() {
    int errnum = 0;
    if (!client.try_connect(errnum)) fail("cannot connect: " + modbus::error_text(errnum));
    read_identity();
    if (settings.imu) {
      const std::uint16_t records = mb1::kRecordsNav | (*settings.imu ? mb1::kRecordsImu : 0);
      write("select the records (imu=" + std::string(*settings.imu ? "on" : "off") + ")",
            mb1::kRecords, 1, &records);
      read_identity();
    }
    check_identity();
    start_stream();
    std::uint16_t seq = 0;
    read("read the last command's sequence number", mb1::kLastSequence, 1, &seq);
    commands.start_after(seq);
    last_ok = Clock::now();
    next_boot_check = last_ok + kBootCheckPeriod;
    spdlog::info(
        "unit: {} serial '{}' firmware {} boot id 0x{:04X}: {} Hz, {}-register records, "
        "FIFO {} records ({})",
        spec, identity.serial_number, identity.firmware, identity.boot_id, identity.rate_hz,
        record_registers, identity.fifo_depth, client.description());
  }

  double rate() const { return identity.rate_hz; }
  std::uint64_t stream_offset() const { return delivered + (out.size() - out_pos); }

  void note(LinkEventKind kind, std::string detail) {
    events.push_back({stream_offset(), kind, std::move(detail)});
    if (kind == LinkEventKind::kCommand || kind == LinkEventKind::kCommandReply) return;
    spdlog::warn("unit: {} at byte {}: {}", to_string(kind), events.back().byte_offset,
                 events.back().detail);
  }

  // Exception 6 while polling: the unit boots (a restart); wait, then look at its boot id.
  void busy(Clock::time_point now, int address) {
    ++stats.busy_replies;
    if (!busy_since) busy_since = now;
    if (now - *busy_since > seconds(kBusyForS))
      fail(fmt::format("register {}: {} for more than {:g} s (the ICD's boot takes up to {:g} s)",
                       address, modbus::error_text(EMBXSBUSY), kBusyForS, mb1::kBootS));
    check_boot = true;
    next_poll = now + kBusyRetry;
  }

  // True when the boot id changed (the restart is then noted and a new stream started).
  bool boot_id_changed(Clock::time_point now) {
    std::uint16_t id = 0;
    int errnum = 0;
    next_boot_check = now + kBootCheckPeriod;
    if (!client.attempt([&](modbus_t* c) { return modbus_read_registers(c, mb1::kBootId, 1, &id); },
                        errnum)) {
      if (modbus::exception_code(errnum) == MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY)
        busy(now, mb1::kBootId);
      return false;
    }
    check_boot = false;
    if (id == identity.boot_id) return false;
    ++stats.restarts;
    note(LinkEventKind::kUnitRestart,
         fmt::format("boot id 0x{:04X} -> 0x{:04X}; the last record before has counter {}; the "
                     "records after are a new stream",
                     identity.boot_id, id, ack));
    read_identity();
    check_identity();
    start_stream();
    return true;
  }

  void poll() {
    std::uint16_t acked[2] = {static_cast<std::uint16_t>(ack >> 16),
                              static_cast<std::uint16_t>(ack & 0xFFFF)};
    std::uint16_t reply[mb1::kMaxWindowRegisters] = {};
    int errnum = 0;
    const bool was_connected = client.connected();
    const bool ok = client.attempt(
        [&](modbus_t* c) {
          return modbus_write_and_read_registers(c, mb1::kAckCounter, 2, acked, mb1::kWindow,
                                                 window_registers, reply);
        },
        errnum);
    const auto now = Clock::now();
    if (!ok) {
      const int code = modbus::exception_code(errnum);
      if (code == MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY) return busy(now, mb1::kWindow);
      if (code != 0)
        fail(fmt::format("poll (write registers {}-{}, read {}-{}): {}", mb1::kAckCounter,
                         mb1::kAckCounter + 1, mb1::kWindow, mb1::kWindow + window_registers - 1,
                         modbus::error_text(errnum)));
      ++stats.failed_polls;
      if (now - last_ok > seconds(kLostAfterS))
        fail(fmt::format("no answer for {:g} s (registers {}..): {}", kLostAfterS, mb1::kWindow,
                         modbus::error_text(errnum)));
      // Repeated at once; only a unit that refuses connections is given a pause.
      next_poll = was_connected || client.connected() ? now : now + kReconnectPause;
      return;
    }
    busy_since.reset();
    last_ok = now;
    if ((check_boot || now >= next_boot_check) && boot_id_changed(now)) {
      next_poll = now;  // the window read belongs to the old acknowledgement: poll again
      return;
    }
    accept(reply, now);
  }

  void accept(const std::uint16_t* reply, Clock::time_point now) {
    const std::uint32_t first = u32(reply);
    const int n = reply[2];
    const std::uint16_t overflow = reply[3];
    if (n > per_window) {  // not a window of this unit's: a reply out of step
      ++stats.failed_polls;
      client.recover();
      next_poll = now;
      return;
    }
    ++stats.polls;
    if (n == 0) {
      next_poll = now + seconds(per_window / rate());
      return;
    }
    const auto gap = static_cast<std::int32_t>(first - (ack + 1));
    if (gap < 0 && ++stale_in_a_row < kStaleBeforeNewStream) {
      ++stats.stale_replies;  // records up to `ack` again: an earlier request's reply
      client.recover();
      next_poll = now;
      return;
    }
    if (gap < 0) {
      ++stats.counter_jumps;
      note(LinkEventKind::kCounterJump,
           fmt::format("the unit keeps answering records from counter {} after "
                       "counter {} was acknowledged; a new stream starts",
                       first, ack));
    } else if (gap > 0) {
      // The FIFO discards its oldest first: records delivered but not yet acknowledged (the
      // last window) may be among them, so `discarded` may exceed the records lost by those.
      const auto discarded = static_cast<std::uint16_t>(overflow - last_overflow);
      if (discarded >= static_cast<std::uint32_t>(gap)) {
        stats.overflow_lost += static_cast<std::uint64_t>(gap);
        note(LinkEventKind::kFifoOverflow,
             fmt::format("{} records lost: the unit's FIFO was full (overflow "
                         "count {} -> {}), counter {} then {}",
                         gap, last_overflow, overflow, ack, first));
      } else if (!boot_id_changed(now)) {
        ++stats.counter_jumps;
        note(LinkEventKind::kCounterJump,
             fmt::format("counter {} then {} ({} overflowed); a new stream starts", ack, first,
                         discarded));
      }
    }
    stale_in_a_row = 0;
    deliver(reply, n, first, overflow, now);
  }

  void deliver(const std::uint16_t* reply, int n, std::uint32_t first, std::uint16_t overflow,
               Clock::time_point now) {
    std::vector<std::uint8_t> payload;
    for (int i = 0; i < n; ++i) {
      const std::uint16_t* record = reply + mb1::kWindowHeader + i * record_registers;
      payload.clear();
      append_bytes(record, kNavPayloadBytes, payload);
      append_frame(static_cast<std::uint8_t>(MessageId::kNav), payload, out);
      if (record_registers == mb1::kNavImuRecord) {
        payload.clear();
        append_bytes(record + kNavPayloadBytes / 2, kImuPayloadBytes, payload);
        append_frame(static_cast<std::uint8_t>(MessageId::kImu), payload, out);
      }
    }
    out_time = now;
    ack = first + static_cast<std::uint32_t>(n) - 1;
    last_overflow = overflow;
    stats.records += static_cast<std::uint64_t>(n);
    if (n == per_window) {
      ++stats.full_windows;
      next_poll = now;
    } else {
      // Half a period more than the missing records need: the next window is then mostly full
      // (about 100 polls/s at 200 Hz) rather than one record short (about 200).
      next_poll = now + seconds((per_window - n + 0.5) / rate());
    }
  }
};

ModbusUnitLink::ModbusUnitLink(const ModbusSettings& settings)
    : impl_(std::make_unique<Impl>(settings)) {
  impl_->open();
}

ModbusUnitLink::~ModbusUnitLink() { close(); }

ReadResult ModbusUnitLink::read_some(std::span<std::uint8_t> buffer,
                                     std::chrono::milliseconds timeout) {
  Impl& m = *impl_;
  if (m.closed) m.fail("link is closed");
  const auto deadline = Clock::now() + timeout;
  bool polled = false;
  for (;;) {
    if (m.out_pos < m.out.size()) {
      const std::size_t n = std::min(buffer.size(), m.out.size() - m.out_pos);
      std::copy_n(m.out.begin() + static_cast<std::ptrdiff_t>(m.out_pos), n, buffer.begin());
      m.out_pos += n;
      m.delivered += n;
      if (m.out_pos == m.out.size()) {
        m.out.clear();
        m.out_pos = 0;
      }
      return {n, m.out_time};
    }
    const auto now = Clock::now();
    if (polled && now >= deadline) return {0, now};
    if (now >= m.next_poll) {
      m.poll();
      polled = true;
      continue;
    }
    if (now >= deadline) return {0, now};
    std::this_thread::sleep_until(std::min(m.next_poll, deadline));
  }
}

void ModbusUnitLink::write(std::span<const std::uint8_t>) {
  impl_->fail(
      "bytes written to a Modbus unit go nowhere: its commands go to the command block "
      "(command_channel())");
}

UnitCommands* ModbusUnitLink::command_channel() noexcept { return &impl_->commands; }

void ModbusUnitLink::close() noexcept {
  if (!impl_) return;
  impl_->client.close();
  impl_->closed = true;
}

std::string ModbusUnitLink::description() const { return impl_->spec; }

LinkCounters ModbusUnitLink::counters() const {
  const ModbusUnitStats& s = stats();
  const modbus::ClientStats& c = impl_->client.stats();
  return {{"records", s.records},
          {"records_lost", s.overflow_lost},
          {"polls", s.polls},
          {"full_windows", s.full_windows},
          {"failed_polls", s.failed_polls},
          {"stale_replies", s.stale_replies},
          {"busy_replies", s.busy_replies},
          {"counter_jumps", s.counter_jumps},
          {"restarts", s.restarts},
          {"commands", s.commands},
          {"reconnects", c.connects > 0 ? c.connects - 1 : 0},
          {"bytes_drained", c.bytes_drained}};
}

std::vector<LinkEvent> ModbusUnitLink::take_events() { return std::exchange(impl_->events, {}); }

const ModbusUnitStats& ModbusUnitLink::stats() const noexcept {
  impl_->stats.commands = impl_->commands.executed();
  return impl_->stats;
}
const ModbusUnitIdentity& ModbusUnitLink::identity() const noexcept { return impl_->identity; }

}  // namespace hilt::rins_io
