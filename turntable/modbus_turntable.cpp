#include "turntable/modbus_turntable.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <functional>
#include <future>
#include <map>
#include <thread>
#include <vector>

#include "core/angles.hpp"
#include "modbus/client.hpp"
#include "turntable/faults.hpp"
#include "turntable/limits.hpp"
#include "turntable/word_codec.hpp"

namespace hilt::turntable {
namespace asio = boost::asio;

namespace {
// Readings a real table cannot give: what a wrong word order or register type produces.
constexpr double kTinyNonZero = 1e-20;  // no encoder or ramp reads this close to 0
constexpr double kMaxPlausibleRateDps = 1e5;
constexpr double kRangeSlackDeg = 1e-3;
constexpr int kEnableConfirmPolls = 10;
constexpr double kEnableConfirmPollS = 0.05;
// A controller answering "busy" (exception 6) is asked again for this long.
constexpr double kBusyRetryForS = 2.0;
// A half-open TCP connection (the controller rebooted without an RST) is noticed by the kernel
// within this much unacknowledged time even between requests.
constexpr double kTcpUserTimeoutS = 2.5;

bool bit(std::uint16_t value, int bit_number) noexcept {
  return bit_number >= 0 && ((value >> bit_number) & 1u) != 0;
}

struct ReadBlock {
  int first;
  int count;
  std::string what;
};

modbus::ClientOptions client_options(const ModbusOptions& o,
                                     std::function<std::uint16_t()> next_heartbeat) {
  modbus::ClientOptions c;
  c.endpoint = o.endpoint;
  c.unit_id = o.unit_id;
  c.response_timeout_s = o.response_timeout_s;
  c.retries = o.retries;
  c.tcp_recovery = modbus::Recovery::kReconnect;
  // RTU has no transaction id: after a failure a late answer to one axis's read must never be
  // taken as the answer to the next axis's read of the same size. The client writes the next
  // heartbeat until its echo comes back (which also feeds the watchdog meanwhile); when none
  // does, it drains the line until it has been quiet for a response timeout.
  c.drain_silence_s = o.response_timeout_s;
  c.resync_register = o.map.heartbeat_address;
  c.resync_value = std::move(next_heartbeat);
  c.tcp_user_timeout_s = kTcpUserTimeoutS;
  c.log_name = "turntable";
  return c;
}
}  // namespace

class ModbusTurntable::Impl {
 public:
  explicit Impl(ModbusOptions options)
      : options_(std::move(options)),
        description_(describe(options_.endpoint, options_.unit_id)),
        work_(asio::make_work_guard(io_)),
        heartbeat_timer_(io_),
        client_(client_options(options_, [this] { return next_heartbeat_value(); })) {
    if (const std::string problem = validate(options_.map); !problem.empty())
      throw InputError("register map " + options_.map.name + ": " + problem);
    plan_status_reads();
    thread_ = std::thread([this] { io_.run(); });
  }

  ~Impl() {
    asio::post(io_, [this] {
      heartbeat_running_ = false;
      heartbeat_timer_.cancel();
      client_.close();
    });
    work_.reset();
    thread_.join();
  }

  // Runs `f` on the I/O thread (the only user of the libmodbus context) and returns its result.
  template <class F>
  auto call(F f) -> decltype(f()) {
    if (std::this_thread::get_id() == thread_.get_id()) return f();
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto result = task.get_future();
    asio::post(io_, [&task] { task(); });
    return result.get();
  }

  // ---- everything below runs on the I/O thread ----

  void connect() {
    std::uint16_t value = 0;
    read_registers("connect: read status", options_.map.status_address, 1, &value);
    spdlog::info("turntable: connected ({}, map {})", description_, options_.map.name);
  }

  Identity identify() {
    const RegisterMap& map = options_.map;
    Identity id;
    id.axis_count = kAxisCount;
    if (map.axis_count_address >= 0) {
      std::uint16_t v = 0;
      read_registers("read number of axes", map.axis_count_address, 1, &v);
      id.axis_count = v;
      if (v != kAxisCount)
        throw Error(fmt::format(
            "identify: the controller reports {} axes (register {}); the map {} describes {}", v,
            map.axis_count_address, map.name, kAxisCount));
    }
    if (map.firmware_address >= 0) {
      std::uint16_t v = 0;
      read_registers("read firmware version", map.firmware_address, 1, &v);
      id.firmware_version = v;
    }
    id.description = fmt::format("{}, map {}", description_, map.name);
    return id;
  }

  TurntableStatus read_status() {
    const RegisterMap& map = options_.map;
    std::map<int, std::uint16_t> regs;
    std::vector<std::uint16_t> buffer;
    for (const ReadBlock& block : status_blocks_) {
      buffer.assign(static_cast<std::size_t>(block.count), 0);
      read_registers(block.what, block.first, block.count, buffer.data());
      for (int i = 0; i < block.count; ++i)
        regs[block.first + i] = buffer[static_cast<std::size_t>(i)];
    }
    auto words = [&](int address) {
      return std::array<std::uint16_t, 2>{regs[address], regs[address + 1]};
    };
    TurntableStatus s;
    const std::uint16_t st = regs[map.status_address];
    const StatusBits& b = map.status_bits;
    s.ready = b.ready < 0 || bit(st, b.ready);
    s.fault_code = regs[map.fault_code_address];
    if (s.fault_code != 0) s.fault_name = fault_name(map, s.fault_code);
    s.fault = b.fault >= 0 ? bit(st, b.fault) : s.fault_code != 0;
    s.emergency_stop = bit(st, b.emergency_stop);
    s.remote_enabled = b.remote_enabled >= 0 ? bit(st, b.remote_enabled) : enabled_.load();
    s.remote_lost = remote_confirmed_ && !s.remote_enabled;
    s.any_moving = bit(st, b.any_moving);
    bool all = true;
    for (int k = 0; k < kAxisCount; ++k) {
      const auto axis = static_cast<Axis>(k);
      const AxisMap& a = map.axes[static_cast<std::size_t>(k)];
      AxisStatus& out = s.axes[static_cast<std::size_t>(k)];
      const auto pos = words(a.actual_position.address);
      const auto rate = words(a.actual_rate.address);
      const double pos_reg = decode_value(a.actual_position, map.word_order, pos.data());
      const double rate_reg = decode_value(a.actual_rate, map.word_order, rate.data());
      check_plausible(pos_reg, "actual position", axis, a.actual_position.address, true);
      check_plausible(rate_reg, "actual rate", axis, a.actual_rate.address, false);
      out.position_deg = wrap_360(a.sign * (pos_reg - a.offset_deg));
      out.rate_dps = a.sign * rate_reg;
      const std::uint16_t ax = regs[a.status_address];
      const AxisStatusBits& xb = map.axis_status_bits;
      out.in_position = bit(ax, xb.in_position);
      out.moving = xb.moving >= 0 ? bit(ax, xb.moving) : std::abs(out.rate_dps) > 0;
      out.limit = bit(ax, xb.limit);
      out.fault = bit(ax, xb.fault);
      all = all && out.in_position;
      s.any_moving = s.any_moving || (b.any_moving < 0 && out.moving);
    }
    s.all_in_position = b.all_in_position >= 0 ? bit(st, b.all_in_position) && all : all;
    // Another host writing the heartbeat during a run: a value hilt did not write.
    if (map.heartbeat_address >= 0 && enabled_ && remote_confirmed_ && s.remote_enabled) {
      const std::uint16_t beat = read_heartbeat();
      // The last value hilt wrote, or the one before it when that write did not arrive.
      if (beat != heartbeat_value_ && beat != static_cast<std::uint16_t>(heartbeat_value_ - 1)) {
        s.fault = true;
        s.fault_name =
            fmt::format("heartbeat register {} reads {}, hilt wrote {}: another host is writing it",
                        map.heartbeat_address, beat, heartbeat_value_);
      }
    }
    return s;
  }

  std::uint16_t next_heartbeat_value() noexcept {
    heartbeat_value_ = static_cast<std::uint16_t>(heartbeat_value_ + 1);
    return heartbeat_value_;
  }

  void write_heartbeat() {
    write_register("write heartbeat", options_.map.heartbeat_address, next_heartbeat_value());
  }

  // A value hilt wrote itself (RTU resynchronises the line with heartbeat writes after a failure).
  bool own_heartbeat(std::uint16_t value) const noexcept {
    return value == heartbeat_value_ || value == static_cast<std::uint16_t>(heartbeat_value_ - 1);
  }

  std::uint16_t read_heartbeat() {
    std::uint16_t v = 0;
    read_registers("read heartbeat", options_.map.heartbeat_address, 1, &v);
    return v;
  }

  void command(const char* what, int code) {
    write_register(fmt::format("write command {} ({})", code, what), options_.map.command_address,
                   static_cast<std::uint16_t>(code));
  }

  // Execute, with the controller's fault in the message when it refuses.
  void execute() {
    try {
      command("execute", options_.map.commands.execute);
    } catch (const ModbusError& e) {
      if (e.exception_code() == 0) throw;
      std::string why;
      try {
        TurntableStatus fault;
        std::uint16_t code = 0;
        read_registers("read fault code", options_.map.fault_code_address, 1, &code);
        fault.fault = code != 0;
        fault.fault_code = code;
        if (code != 0) fault.fault_name = fault_name(options_.map, code);
        if (fault.fault) why = "; " + fault_description(fault);
      } catch (const Error&) {
      }
      throw ModbusError(e.what() + why, e.address(), e.errnum(), e.exception_code());
    }
  }

  void write_move(Axis axis, double position_deg, double max_rate_dps, double accel_dps2) {
    const RegisterMap& map = options_.map;
    const AxisMap& a = map.axes[static_cast<std::size_t>(axis)];
    const std::string name = axis_name(axis);
    double reg_pos = a.sign * position_deg + a.offset_deg;
    reg_pos = map.position_range == PositionRange::k0To360 ? wrap_360(reg_pos) : wrap_180(reg_pos);
    write_register("write mode axis " + name, a.mode_address,
                   static_cast<std::uint16_t>(map.modes.position));
    write_value("write target position axis " + name, a.target_position, reg_pos);
    write_value("write maximum rate axis " + name, a.max_rate, max_rate_dps);
    write_value("write acceleration axis " + name, a.accel, accel_dps2);
  }

  void write_rate(Axis axis, double rate_dps, double accel_dps2) {
    const RegisterMap& map = options_.map;
    const AxisMap& a = map.axes[static_cast<std::size_t>(axis)];
    const std::string name = axis_name(axis);
    write_register("write mode axis " + name, a.mode_address,
                   static_cast<std::uint16_t>(map.modes.rate));
    write_value("write target rate axis " + name, a.target_rate, a.sign * rate_dps);
    write_value("write acceleration axis " + name, a.accel, accel_dps2);
  }

  void start_heartbeat() {
    heartbeat_running_ = true;
    heartbeat_failing_ = false;
    next_beat_ = std::chrono::steady_clock::now();
    schedule_heartbeat();
  }

  void stop_heartbeat() noexcept {
    heartbeat_running_ = false;
    heartbeat_timer_.cancel();
  }

  // ---- state shared with the caller threads ----
  ModbusOptions options_;
  std::string description_;
  std::atomic<bool> enabled_{false};
  // The controller has confirmed remote control since hilt's last enable (cleared by disable).
  std::atomic<bool> remote_confirmed_{false};
  std::atomic<std::uint64_t> heartbeats_{0};

 private:
  void plan_status_reads() {
    const RegisterMap& map = options_.map;
    std::vector<ReadBlock> items = {{map.status_address, 1, "status"},
                                    {map.fault_code_address, 1, "fault code"}};
    for (int k = 0; k < kAxisCount; ++k) {
      const AxisMap& a = map.axes[static_cast<std::size_t>(k)];
      const std::string name = axis_name(static_cast<Axis>(k));
      items.push_back({a.actual_position.address, register_count(a.actual_position.type),
                       "actual position axis " + name});
      items.push_back(
          {a.actual_rate.address, register_count(a.actual_rate.type), "actual rate axis " + name});
      items.push_back({a.status_address, 1, "axis status axis " + name});
    }
    std::sort(items.begin(), items.end(),
              [](const ReadBlock& x, const ReadBlock& y) { return x.first < y.first; });
    // Only exactly adjacent registers are merged: a gap may be an unknown address (exception 2).
    for (const ReadBlock& item : items) {
      if (!status_blocks_.empty()) {
        ReadBlock& last = status_blocks_.back();
        if (last.first + last.count == item.first &&
            last.count + item.count <= MODBUS_MAX_READ_REGISTERS) {
          last.count += item.count;
          last.what += ", " + item.what;
          continue;
        }
      }
      status_blocks_.push_back(item);
    }
    for (ReadBlock& block : status_blocks_) block.what = "read " + block.what;
  }

  void check_plausible(double value, const char* what, Axis axis, int address,
                       bool position) const {
    bool ok = std::isfinite(value) && !(value != 0 && std::abs(value) < kTinyNonZero);
    if (ok && position) {
      ok = options_.map.position_range == PositionRange::k0To360
               ? value >= -kRangeSlackDeg && value < 360 + kRangeSlackDeg
               : value >= -180 - kRangeSlackDeg && value < 180 + kRangeSlackDeg;
    }
    if (ok && !position) ok = std::abs(value) <= kMaxPlausibleRateDps;
    if (!ok)
      throw Error(fmt::format(
          "implausible {} axis {} (register {}): {:g}: check the map's word order ({}) and "
          "register types against the controller ({})",
          what, axis_name(axis), address, value, to_string(options_.map.word_order), description_));
  }

  void schedule_heartbeat() {
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(options_.map.heartbeat_period_s));
    next_beat_ = std::max(next_beat_ + period, std::chrono::steady_clock::now());
    heartbeat_timer_.expires_at(next_beat_);
    heartbeat_timer_.async_wait([this](const boost::system::error_code& ec) {
      if (ec || !heartbeat_running_) return;
      beat();
      schedule_heartbeat();
    });
  }

  // One attempt only: the heartbeat must not hold the I/O thread through retries.
  void beat() noexcept {
    int errnum = 0;
    const int address = options_.map.heartbeat_address;
    const std::uint16_t value = next_heartbeat_value();
    if (client_.attempt([&](modbus_t* c) { return modbus_write_register(c, address, value); },
                        errnum)) {
      ++heartbeats_;
      if (heartbeat_failing_) spdlog::info("turntable: heartbeat restored ({})", description_);
      heartbeat_failing_ = false;
      return;
    }
    if (client_.connected() && modbus::exception_code(errnum) != 0) client_.recover();
    if (!heartbeat_failing_)
      spdlog::warn(
          "turntable: write heartbeat (register {}) failed: {} ({}); the controller's watchdog "
          "will stop the table",
          options_.map.heartbeat_address, modbus::error_text(errnum), description_);
    heartbeat_failing_ = true;
  }

  // The client's retry policy, and "busy" (exception 6) asked again for kBusyRetryForS. Every
  // write hilt makes is absolute (targets, mode, a command code, the next heartbeat value), so a
  // write executed whose reply was lost is safe to repeat.
  template <class Op>
  void transact(const std::string& what, int address, Op op) {
    client_.transact_through_busy(what, address, op, kBusyRetryForS, [&] {
      spdlog::debug("turntable: {} (register {}): busy, asking again", what, address);
    });
  }

  void read_registers(const std::string& what, int address, int count, std::uint16_t* dest) {
    transact(what, address,
             [&](modbus_t* c) { return modbus_read_registers(c, address, count, dest); });
  }

  void write_register(const std::string& what, int address, std::uint16_t value) {
    transact(what, address, [&](modbus_t* c) { return modbus_write_register(c, address, value); });
  }

  void write_value(const std::string& what, const ValueRegister& reg, double value) {
    std::uint16_t w[2] = {0, 0};
    encode_value(reg, options_.map.word_order, value, w);
    if (register_count(reg.type) == 1) {
      write_register(what, reg.address, w[0]);
    } else {
      transact(what, reg.address,
               [&](modbus_t* c) { return modbus_write_registers(c, reg.address, 2, w); });
    }
  }

  std::vector<ReadBlock> status_blocks_;
  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_;
  asio::steady_timer heartbeat_timer_;
  std::thread thread_;
  modbus::Client client_;
  std::uint16_t heartbeat_value_ = 0;
  bool heartbeat_running_ = false;
  bool heartbeat_failing_ = false;
  std::chrono::steady_clock::time_point next_beat_{};
};

ModbusTurntable::ModbusTurntable(ModbusOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

ModbusTurntable::~ModbusTurntable() {
  if (impl_->enabled_) {
    spdlog::warn("turntable: still enabled at shutdown: stopping all axes and disabling ({})",
                 impl_->description_);
    disable();
  }
}

void ModbusTurntable::connect() {
  impl_->call([this] { impl_->connect(); });
}

Identity ModbusTurntable::identify() {
  return impl_->call([this] { return impl_->identify(); });
}

void ModbusTurntable::enable() {
  const TurntableStatus s = impl_->call([this] { return impl_->read_status(); });
  const RegisterMap& map = impl_->options_.map;
  if (s.emergency_stop || s.fault)
    throw FaultError(fmt::format("enable refused: {} ({}); {}", fault_description(s),
                                 impl_->description_,
                                 s.emergency_stop ? "release it, then clear the fault"
                                                  : "clear it once its cause is gone (hilt "
                                                    "turntable clear-fault)"));
  if (!s.ready)
    throw Error(fmt::format("enable refused: controller not ready ({})", impl_->description_));
  refuse_foreign_master(s);
  impl_->call([this] {
    impl_->write_heartbeat();
    impl_->command("enable", impl_->options_.map.commands.enable);
    impl_->enabled_ = true;
    impl_->start_heartbeat();
  });
  for (int poll = 0; poll < kEnableConfirmPolls; ++poll) {
    const TurntableStatus now = impl_->call([this] { return impl_->read_status(); });
    if (now.remote_enabled) {
      impl_->remote_confirmed_ = true;
      spdlog::info("turntable: remote control enabled, heartbeat every {} ms ({})",
                   std::lround(map.heartbeat_period_s * 1000), impl_->description_);
      return;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(kEnableConfirmPollS));
  }
  disable();
  throw Error(fmt::format("enable: the controller did not report remote control enabled ({})",
                          impl_->description_));
}

// Another host driving the table (docs/turntable.md "Another host driving the same table"):
// remote control already enabled, or the heartbeat register changing while hilt writes nothing.
void ModbusTurntable::refuse_foreign_master(const TurntableStatus& s) {
  const RegisterMap& map = impl_->options_.map;
  if (map.status_bits.remote_enabled >= 0 && s.remote_enabled)
    throw FaultError(fmt::format(
        "enable refused: remote control is already enabled (status register {} bit {}): another "
        "host is driving the table ({}); hilt wrote nothing",
        map.status_address, map.status_bits.remote_enabled, impl_->description_));
  const double watch_s = impl_->options_.foreign_master_watch_s;
  if (map.heartbeat_address < 0 || watch_s <= 0) return;
  auto read_beat = [this] { return impl_->call([this] { return impl_->read_heartbeat(); }); };
  std::uint16_t first = 0;
  try {
    first = read_beat();
  } catch (const ModbusError& e) {
    // Not watchable: enable's own heartbeat write reports the problem in its words.
    spdlog::warn("turntable: cannot watch the heartbeat for another host: {}", e.what());
    return;
  }
  const auto start = std::chrono::steady_clock::now();
  constexpr auto kPoll = std::chrono::milliseconds(50);
  while (std::chrono::steady_clock::now() - start < std::chrono::duration<double>(watch_s)) {
    std::this_thread::sleep_for(kPoll);
    const std::uint16_t now = read_beat();
    if (now != first && impl_->call([&] { return impl_->own_heartbeat(now); })) {
      first = now;  // hilt's own resynchronising write, not another host's
      continue;
    }
    if (now != first)
      throw FaultError(fmt::format(
          "enable refused: the heartbeat register {} changed from {} to {} within {:.2f} s while "
          "hilt wrote nothing: another host is driving the table ({}); hilt wrote nothing",
          map.heartbeat_address, first, now,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
          impl_->description_));
  }
}

void ModbusTurntable::disable() noexcept {
  try {
    impl_->call([this] {
      impl_->stop_heartbeat();
      const bool was_enabled = impl_->enabled_.exchange(false);
      impl_->remote_confirmed_ = false;
      const CommandCodes& c = impl_->options_.map.commands;
      std::string failure;
      try {
        impl_->command("stop all", c.stop_all);
      } catch (const std::exception& e) {
        failure = e.what();
      }
      try {
        impl_->command("disable", c.disable);
      } catch (const std::exception& e) {
        if (failure.empty()) failure = e.what();
      }
      if (!failure.empty())
        spdlog::error(
            "turntable: stop and disable failed: {}; without heartbeats the controller's "
            "watchdog stops the table",
            failure);
      else if (was_enabled)
        spdlog::info("turntable: all axes stopped, remote control disabled ({})",
                     impl_->description_);
    });
  } catch (const std::exception& e) {
    spdlog::error("turntable: disable: {}", e.what());
  }
}

void ModbusTurntable::move_to(Axis axis, double position_deg, double max_rate_dps,
                              double accel_dps2) {
  check_move(impl_->options_.limits, axis, position_deg, max_rate_dps, accel_dps2);
  if (!impl_->enabled_)
    throw Error(
        fmt::format("move axis {}: remote control is not enabled (enable first)", axis_name(axis)));
  impl_->call([&] {
    impl_->write_move(axis, position_deg, max_rate_dps, accel_dps2);
    impl_->execute();
  });
}

void ModbusTurntable::move_axes(const std::array<double, kAxisCount>& positions_deg,
                                const std::array<double, kAxisCount>& max_rate_dps,
                                const std::array<double, kAxisCount>& accel_dps2) {
  for (int k = 0; k < kAxisCount; ++k) {
    const auto i = static_cast<std::size_t>(k);
    check_move(impl_->options_.limits, static_cast<Axis>(k), positions_deg[i], max_rate_dps[i],
               accel_dps2[i]);
  }
  if (!impl_->enabled_) throw Error("move axes: remote control is not enabled (enable first)");
  impl_->call([&] {
    for (int k = 0; k < kAxisCount; ++k) {
      const auto i = static_cast<std::size_t>(k);
      impl_->write_move(static_cast<Axis>(k), positions_deg[i], max_rate_dps[i], accel_dps2[i]);
    }
    impl_->execute();
  });
}

void ModbusTurntable::set_rate(Axis axis, double rate_dps, double accel_dps2) {
  check_rate(impl_->options_.limits, axis, rate_dps, accel_dps2);
  if (!impl_->enabled_)
    throw Error(
        fmt::format("rate axis {}: remote control is not enabled (enable first)", axis_name(axis)));
  impl_->call([&] {
    impl_->write_rate(axis, rate_dps, accel_dps2);
    impl_->execute();
  });
}

void ModbusTurntable::stop_all() noexcept {
  try {
    impl_->call([this] { impl_->command("stop all", impl_->options_.map.commands.stop_all); });
  } catch (const std::exception& e) {
    spdlog::error("turntable: stop all failed: {}", e.what());
  }
}

void ModbusTurntable::clear_fault() {
  impl_->call([this] { impl_->command("clear fault", impl_->options_.map.commands.clear_fault); });
  const TurntableStatus s = status();
  if (s.fault)
    throw FaultError("clear fault: " + fault_description(s) +
                     " persists: its cause is still present");
  spdlog::info("turntable: fault cleared ({})", impl_->description_);
}

TurntableStatus ModbusTurntable::status() {
  return impl_->call([this] { return impl_->read_status(); });
}

const ModbusOptions& ModbusTurntable::options() const noexcept { return impl_->options_; }
bool ModbusTurntable::enabled() const noexcept { return impl_->enabled_; }
std::uint64_t ModbusTurntable::heartbeats_written() const noexcept { return impl_->heartbeats_; }

void ModbusTurntable::suspend_heartbeat() noexcept {
  try {
    impl_->call([this] { impl_->stop_heartbeat(); });
    spdlog::warn("turntable: heartbeat suspended (fault drill)");
  } catch (...) {
  }
}

}  // namespace hilt::turntable
