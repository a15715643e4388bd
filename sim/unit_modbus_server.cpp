#include "sim/unit_modbus_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pty.h>
#include <spdlog/spdlog.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "modbus/handle.hpp"
#include "modbus/server_loop.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/rins_mb1.hpp"
#include "rins_io/stream_parser.hpp"
#include "sim/random.hpp"
#include "sim/raw_pty.hpp"

namespace hilt::sim {
namespace mb1 = rins_io::mb1;
namespace {

constexpr int kRegisters = mb1::kLastResult + 1;
constexpr long kTickUs = 10'000;
constexpr std::size_t kNavBytes = rins_io::kNavPayloadBytes, kImuBytes = rins_io::kImuPayloadBytes;
constexpr int kMaxCommandParams = 10;  // the longest payload, NAV_RESET, is 20 bytes

struct Record {
  std::uint32_t counter;
  std::array<std::uint8_t, kNavBytes + kImuBytes> bytes;
};

bool in(int a, int first, int count) { return a >= first && a < first + count; }

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}
void put_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

void UnitModbusOptions::validate() const {
  if (!(drop_replies >= 0 && drop_replies < 1))
    throw InputError("--unit-modbus-drop-replies: must be within [0, 1)");
  if (!(reply_delay_s >= 0 && reply_delay_s <= 60))
    throw InputError("--unit-modbus-reply-delay: must be within [0, 60] s");
  if (!(delay_fraction > 0 && delay_fraction <= 1))
    throw InputError("--unit-modbus-reply-delay: the fraction must be within (0, 1]");
  if (restart_at_s && !(*restart_at_s > 0)) throw InputError("--unit-restart-at: must be > 0 s");
  if (fail_at_s && !(*fail_at_s > 0)) throw InputError("--unit-modbus-fail-at: must be > 0 s");
  if (silent_at_s && !(*silent_at_s > 0))
    throw InputError("--unit-modbus-silent-at: must be > 0 s");
  if (fifo_depth < 2 || fifo_depth > 65535)
    throw InputError("--unit-modbus-fifo: must be within 2..65535 records");
  if (tcp_port < 0 || tcp_port > 65535)
    throw InputError("--unit-modbus-port: must be within 0..65535");
}

struct UnitModbusServer::Impl final : rins_io::FrameHandler, modbus::ServedDevice {
  Impl(const UnitModbusOptions& o, rins_io::ByteSink& unit)
      : options(o), to_unit(unit), random(o.seed ^ 0x6D6275), parser(*this) {
    mapping.reset(modbus_mapping_new(0, 0, kRegisters, 0));
    if (!mapping) throw Error("unit Modbus server: cannot allocate the register mapping");
    boot_id = new_boot_id();
    next_counter = o.counter_start;
  }

  UnitModbusOptions options;
  rins_io::ByteSink& to_unit;
  Random random;
  modbus::Mapping mapping;
  int pty_master = -1, pty_slave = -1, port = 0;
  std::string spec, symlink;

  mutable std::mutex mutex;  // everything below
  rins_io::StreamParser parser;
  std::deque<Record> fifo;
  std::optional<Record> pending_nav;  // waiting for its IMU frame (records with IMU)
  std::uint16_t overflow = 0, boot_id = 0, records_reg = mb1::kRecordsNav, status = 0;
  std::uint16_t last_sequence = 0, last_result = 0;
  std::optional<std::pair<std::uint8_t, std::uint16_t>> pending_command;  // id, sequence
  std::optional<std::uint32_t> first_counter;  // the world's, for the restart drill
  bool restarted = false;
  bool failed = false, silent = false;         // the fail drills, once their time has come
  std::optional<std::uint32_t> booting_until;  // world counter at the end of the boot
  std::uint32_t counter_offset = 0;            // added to the world's counter after a restart
  std::uint32_t next_counter = 0;              // of the next record (register 100 when empty)
  UnitModbusCounters counters;

  std::uint16_t new_boot_id() { return static_cast<std::uint16_t>(1 + random.next() % 0xFFFF); }
  int record_registers() const {
    return (records_reg & mb1::kRecordsImu) ? mb1::kNavImuRecord : mb1::kNavRecord;
  }

  // ---- the unit's side (on_bytes, under the mutex) ----

  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id == static_cast<std::uint8_t>(rins_io::MessageId::kNav) &&
        f.payload.size() == kNavBytes) {
      nav(f.payload.data());
    } else if (f.id == static_cast<std::uint8_t>(rins_io::MessageId::kImu) &&
               f.payload.size() == kImuBytes && pending_nav) {
      Record r = *pending_nav;
      pending_nav.reset();
      if (le32(f.payload.data()) + counter_offset != r.counter) return;
      std::copy(f.payload.begin(), f.payload.end(), r.bytes.begin() + kNavBytes);
      put_le32(r.bytes.data() + kNavBytes, r.counter);
      push(r);
    } else if (f.id == static_cast<std::uint8_t>(rins_io::MessageId::kAck) &&
               f.payload.size() == 2 && pending_command && pending_command->first == f.payload[0]) {
      last_sequence = pending_command->second;
      last_result = f.payload[1];
      pending_command.reset();
      ++counters.commands;
    }
  }

  void nav(const std::uint8_t* payload) {
    const std::uint32_t world_counter = le32(payload);
    if (!first_counter) first_counter = world_counter;
    status = static_cast<std::uint16_t>(payload[4] | payload[5] << 8);
    const double rig_s = (world_counter - *first_counter) / rins_io::kNavRateHz;
    if (options.restart_at_s && !restarted && rig_s >= *options.restart_at_s)
      restart(world_counter);
    if (options.fail_at_s && !failed && rig_s >= *options.fail_at_s) {
      failed = true;
      spdlog::info("sim unit: failing at {:.3f} s of rig time: exception 4 to every request",
                   rig_s);
    }
    if (options.silent_at_s && !silent && rig_s >= *options.silent_at_s) {
      silent = true;
      spdlog::info("sim unit: silent at {:.3f} s of rig time: no reply to any request", rig_s);
    }
    if (booting_until) {
      if (static_cast<std::int32_t>(world_counter - *booting_until) < 0) return;
      booting_until.reset();
      spdlog::info("sim unit: booted (boot id 0x{:04X})", boot_id);
    }
    Record r{world_counter + counter_offset, {}};
    std::copy(payload, payload + kNavBytes, r.bytes.begin());
    put_le32(r.bytes.data(), r.counter);
    if (record_registers() == mb1::kNavImuRecord) {
      pending_nav = r;
      return;
    }
    push(r);
  }

  void push(const Record& r) {
    ++counters.records;
    if (fifo.size() >= static_cast<std::size_t>(options.fifo_depth)) {
      fifo.pop_front();
      overflow = static_cast<std::uint16_t>(overflow + 1);
      ++counters.overflowed;
    }
    fifo.push_back(r);
    next_counter = r.counter + 1;
  }

  void restart(std::uint32_t world_counter) {
    restarted = true;
    ++counters.restarts;
    fifo.clear();
    pending_nav.reset();
    pending_command.reset();
    overflow = 0;
    boot_id = new_boot_id();
    records_reg = mb1::kRecordsNav;
    const auto boot_cycles =
        static_cast<std::uint32_t>(std::lround(options.boot_s * rins_io::kNavRateHz));
    booting_until = world_counter + boot_cycles;
    // The first record after the boot gets an arbitrary counter.
    const auto start = static_cast<std::uint32_t>(random.next());
    counter_offset = start - *booting_until;
    next_counter = start;
    spdlog::info("sim unit: restart at {:.3f} s of rig time (boot {:g} s)",
                 (world_counter - *first_counter) / rins_io::kNavRateHz, options.boot_s);
  }

  // ---- the host's side (server thread) ----

  void fill_registers_locked() {
    std::uint16_t* t = mapping->tab_registers;
    t[mb1::kIcdRevision] = mb1::kRevision;
    t[mb1::kNavRate] = static_cast<std::uint16_t>(rins_io::kNavRateHz);
    t[mb1::kRecordSize] = static_cast<std::uint16_t>(record_registers());
    t[mb1::kFifoDepth] = static_cast<std::uint16_t>(options.fifo_depth);
    for (int i = 0; i < 8; ++i) {
      const auto byte = [&](std::size_t k) -> std::uint16_t {
        return k < options.serial_number.size()
                   ? static_cast<std::uint8_t>(options.serial_number[k])
                   : 0;
      };
      t[mb1::kSerialNumber + i] = static_cast<std::uint16_t>(byte(2 * i) << 8 | byte(2 * i + 1));
    }
    t[mb1::kFirmware] = options.firmware;
    t[mb1::kBootId] = boot_id;
    const std::uint32_t oldest = fifo.empty() ? next_counter : fifo.front().counter;
    t[mb1::kOldestCounter] = static_cast<std::uint16_t>(oldest >> 16);
    t[mb1::kOldestCounter + 1] = static_cast<std::uint16_t>(oldest & 0xFFFF);
    t[mb1::kFifoCount] = static_cast<std::uint16_t>(fifo.size());
    t[mb1::kOverflowCount] = overflow;
    t[mb1::kLatestStatus] = status;
    const int size = record_registers();
    const int n = std::min<int>(mb1::records_per_window(size), static_cast<int>(fifo.size()));
    t[mb1::kWindow] = t[mb1::kOldestCounter];
    t[mb1::kWindow + 1] = t[mb1::kOldestCounter + 1];
    t[mb1::kWindow + 2] = static_cast<std::uint16_t>(n);
    t[mb1::kWindow + 3] = overflow;
    std::fill(t + mb1::kWindow + mb1::kWindowHeader, t + mb1::kWindow + mb1::kMaxWindowRegisters,
              0);
    for (int i = 0; i < n; ++i) {
      const Record& r = fifo[static_cast<std::size_t>(i)];
      std::uint16_t* out = t + mb1::kWindow + mb1::kWindowHeader + i * size;
      for (int k = 0; k < size; ++k)
        out[k] = static_cast<std::uint16_t>(r.bytes[2 * k] << 8 | r.bytes[2 * k + 1]);
    }
    t[mb1::kRecords] = records_reg;
    t[mb1::kLastSequence] = last_sequence;
    t[mb1::kLastResult] = last_result;
  }

  // Exception code for a read of [a, a+count); 0 when allowed.
  int check_read(int a, int count) const {
    if (count < 1 || count > MODBUS_MAX_READ_REGISTERS) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
    const int window = mb1::window_registers(record_registers());
    if (in(a, mb1::kWindow, mb1::kMaxWindowRegisters)) {
      if (a != mb1::kWindow) return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;  // ICD: exception 3
      return count <= window ? 0 : MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
    }
    for (int r = a; r < a + count; ++r) {
      const bool readable = in(r, 0, mb1::kIdentityCount) || in(r, mb1::kOldestCounter, 5) ||
                            in(r, mb1::kAckCounter, 2) || r == mb1::kRecords ||
                            in(r, mb1::kLastSequence, 2);
      if (!readable) return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
    }
    return 0;
  }

  // Applies a write of `values` at `a`; returns an exception code, 0 when done. A command frame
  // for the unit is left in `command`.
  int apply_write_locked(int a, const std::vector<std::uint16_t>& v,
                         std::vector<std::uint8_t>& command) {
    const int count = static_cast<int>(v.size());
    if (a == mb1::kAckCounter && count == 2) {
      acknowledge((std::uint32_t{v[0]} << 16) | v[1]);
      return 0;
    }
    if (a == mb1::kRecords && count == 1) {
      if ((v[0] & mb1::kRecordsNav) == 0 || (v[0] & ~(mb1::kRecordsNav | mb1::kRecordsImu)) != 0 ||
          ((v[0] & mb1::kRecordsImu) && !options.imu_available))
        return MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
      if (v[0] != records_reg) {
        records_reg = v[0];
        fifo.clear();  // the records change shape: a new stream
        pending_nav.reset();
      }
      return 0;
    }
    if (a == mb1::kCommand && count >= mb1::kCommandHeader &&
        count <= mb1::kCommandHeader + kMaxCommandParams) {
      const auto id = static_cast<std::uint8_t>(v[0]);
      const std::uint16_t seq = v[1];
      std::vector<std::uint8_t> payload;
      for (int i = mb1::kCommandHeader; i < count; ++i) {
        payload.push_back(static_cast<std::uint8_t>(v[static_cast<std::size_t>(i)] >> 8));
        payload.push_back(static_cast<std::uint8_t>(v[static_cast<std::size_t>(i)] & 0xFF));
      }
      if (v[0] > 0xFF || id < 0x10 || id > 0x14) {  // unknown: answered at once
        last_sequence = seq;
        last_result = static_cast<std::uint16_t>(rins_io::AckResult::kUnknownCommand);
        return 0;
      }
      pending_command = {id, seq};
      rins_io::append_frame(id, payload, command);
      return 0;
    }
    return MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS;
  }

  void acknowledge(std::uint32_t c) {
    if (fifo.empty()) return;
    const std::uint32_t d = c - fifo.front().counter;
    if (d >= fifo.size()) return;  // outside the FIFO: ignored
    fifo.erase(fifo.begin(), fifo.begin() + static_cast<std::ptrdiff_t>(d + 1));
  }

  static std::uint16_t be16(const std::uint8_t* p) {
    return static_cast<std::uint16_t>(p[0] << 8 | p[1]);
  }

  // Parses, executes and answers one request (or not: the drills).
  void handle(modbus_t* ctx, const std::uint8_t* q, int len) override {
    const int hl = modbus_get_header_length(ctx);
    const int fc = q[hl];
    const std::uint8_t* body = q + hl + 1;
    int exception = 0;
    std::vector<std::uint8_t> command;
    bool drop = false, delay = false;
    {
      std::lock_guard lock(mutex);
      ++counters.requests;
      drop = silent || (options.drop_replies > 0 && random.uniform() < options.drop_replies);
      delay = options.reply_delay_s > 0 && random.uniform() < options.delay_fraction;
      if (failed) {
        exception = MODBUS_EXCEPTION_SLAVE_OR_SERVER_FAILURE;
      } else if (booting_until) {
        exception = MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY;
      } else if (fc == MODBUS_FC_READ_HOLDING_REGISTERS) {
        exception = check_read(be16(body), be16(body + 2));
      } else if (fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS ||
                 fc == MODBUS_FC_WRITE_AND_READ_REGISTERS) {
        const std::uint8_t* w = fc == MODBUS_FC_WRITE_MULTIPLE_REGISTERS ? body : body + 4;
        const int a = be16(w), count = be16(w + 2), bytes = w[4];
        if (count < 1 || count > MODBUS_MAX_WR_WRITE_REGISTERS || bytes != 2 * count ||
            (w + 5 + bytes) - q > len) {
          exception = MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE;
        } else {
          std::vector<std::uint16_t> values(static_cast<std::size_t>(count));
          for (int i = 0; i < count; ++i) values[static_cast<std::size_t>(i)] = be16(w + 5 + 2 * i);
          if (fc == MODBUS_FC_WRITE_AND_READ_REGISTERS)
            exception = check_read(be16(body), be16(body + 2));
          if (exception == 0) exception = apply_write_locked(a, values, command);
        }
      } else {
        exception = MODBUS_EXCEPTION_ILLEGAL_FUNCTION;
      }
      if (exception != 0) ++counters.exceptions;
      fill_registers_locked();
      if (drop) ++counters.dropped;
      if (delay && !drop) ++counters.delayed;
    }
    if (!command.empty()) to_unit.on_bytes(command);
    if (drop) return;
    if (delay) std::this_thread::sleep_for(std::chrono::duration<double>(options.reply_delay_s));
    std::lock_guard lock(mutex);
    if (exception != 0) {
      modbus_reply_exception(ctx, q, static_cast<unsigned>(exception));
      return;
    }
    // The registers as they were when the request was executed (FC 23: after its write, which
    // libmodbus' reply also stores into the mapping: 300-301 and 400.. read back what was written).
    modbus_reply(ctx, q, len, mapping.get());
  }

  // ---- transports (modbus::ServerLoop: one host at a time) ----

  void start_tcp() {
    port = loop.start_tcp("127.0.0.1", options.tcp_port, 4, "--unit-modbus-port", options.unit_id);
    spec =
        "modbus-tcp:127.0.0.1:" + std::to_string(port) + "?unit=" + std::to_string(options.unit_id);
  }

  void start_pty() {
    const RawPty pty = open_raw_pty("unit Modbus server");
    pty_master = pty.master;
    pty_slave = pty.slave;
    spec = "modbus-rtu:" + pty.name + "?baud=460800&unit=" + std::to_string(options.unit_id);
    if (!options.pty_symlink.empty()) {
      point_symlink(options.pty_symlink, pty.name);
      symlink = options.pty_symlink;
    }
    loop.start_rtu(pty.master, options.unit_id, "unit Modbus server");
  }

  void shutdown() noexcept {
    loop.stop();
    if (pty_master != -1) ::close(pty_master);
    if (pty_slave != -1) ::close(pty_slave);
    if (!symlink.empty()) {
      std::error_code ec;
      std::filesystem::remove(symlink, ec);
    }
  }

  modbus::ServerLoop loop{*this, {kTickUs, true, "sim unit"}};
};

UnitModbusServer::UnitModbusServer(const UnitModbusOptions& options, rins_io::ByteSink& to_unit)
    : impl_(std::make_unique<Impl>(options, to_unit)) {
  options.validate();
  if (options.transport == UnitModbusOptions::Transport::kTcp)
    impl_->start_tcp();
  else
    impl_->start_pty();
  spdlog::info("sim unit: RINS-MB-1 server on {} (FIFO {} records, boot id 0x{:04X})", impl_->spec,
               options.fifo_depth, impl_->boot_id);
}

UnitModbusServer::~UnitModbusServer() { impl_->shutdown(); }

void UnitModbusServer::on_bytes(std::span<const std::uint8_t> bytes) {
  std::lock_guard lock(impl_->mutex);
  impl_->parser.feed(bytes);
}

const std::string& UnitModbusServer::link_spec() const noexcept { return impl_->spec; }
int UnitModbusServer::port() const noexcept { return impl_->port; }
UnitModbusCounters UnitModbusServer::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}
std::uint16_t UnitModbusServer::boot_id() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->boot_id;
}

}  // namespace hilt::sim
