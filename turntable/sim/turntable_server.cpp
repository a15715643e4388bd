#include "turntable/sim/turntable_server.hpp"

#include <fmt/format.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <thread>

#include "core/error.hpp"
#include "modbus/handle.hpp"
#include "modbus/server_loop.hpp"
#include "sim/turntable_model.hpp"
#include "turntable/word_codec.hpp"

namespace hilt::turntable_sim {

using namespace hilt::turntable;  // the client's vocabulary: axes, limits, register maps
namespace {

// TT-MB-1 layout.
constexpr int kStatus = 0, kFault = 1, kHeartbeat = 2, kCommand = 3, kAxisCountReg = 4,
              kFirmware = 5;
constexpr int kAxisBase = 100, kAxisStride = 20;
constexpr int kMode = 0, kTargetPos = 2, kTargetRate = 4, kMaxRate = 6, kAccel = 8, kActualPos = 10,
              kActualRate = 12, kAxisStatus = 14;
constexpr int kFaultFollowing = 1, kFaultEstop = 3, kFaultAmplifier = 5, kFaultWatchdog = 7;
constexpr int kExIllegalFunction = 1, kExIllegalAddress = 2, kExIllegalValue = 3,
              kExDeviceFailure = 4, kExBusy = 6;
constexpr int kCmdEnable = 1, kCmdExecute = 5;
using WallClock = std::chrono::steady_clock;

double seconds_since(WallClock::time_point t) {
  return std::chrono::duration<double>(WallClock::now() - t).count();
}

constexpr long kPollUs = 10'000;  // loop tick: watchdog and register refresh

int axis_base(int k) { return kAxisBase + kAxisStride * k; }

// Which axis (0..2) and offset an address belongs to; -1 when it is not an axis register.
int axis_of(int address, int* offset) {
  if (address < kAxisBase || address >= kAxisBase + 3 * kAxisStride) return -1;
  *offset = (address - kAxisBase) % kAxisStride;
  return (address - kAxisBase) / kAxisStride;
}

bool readable(int address) {
  if (address >= 0 && address <= kFirmware) return true;
  int off = 0;
  if (axis_of(address, &off) < 0) return false;
  return off == kMode || (off >= kTargetPos && off <= kAxisStatus);
}

bool writable(int address) {
  if (address == kHeartbeat || address == kCommand) return true;
  int off = 0;
  if (axis_of(address, &off) < 0) return false;
  return off == kMode || (off >= kTargetPos && off < kActualPos);
}

}  // namespace

class TurntableServer::Impl final : public modbus::ServedDevice {
 public:
  Impl(ModelAccess access, TurntableServerOptions options)
      : access_(std::move(access)), options_(std::move(options)), rng_(options_.drills.seed) {
    mapping_.reset(modbus_mapping_new(0, 0, kRegisterCount, 0));
    if (!mapping_) throw Error("turntable server: cannot allocate the register mapping");
    last_heartbeat_change_ = std::chrono::steady_clock::now();
    std::lock_guard lock(mutex_);
    with_model([&] { refresh_locked(); });
  }

  // Runs `body` with model_ and t_ set, inside the owner's access (mutex_ held by the caller).
  template <class F>
  void with_model(F body) {
    access_([&](sim::TurntableModel& model, double t_s) {
      model_ = &model;
      t_ = t_s;
      body();
      model_ = nullptr;
    });
  }

  ~Impl() { stop(); }

  void start_tcp() {
    bound_port_ = loop_.start_tcp(options_.address, options_.port, 8, "turntable server");
    spdlog::info("sim table: Modbus TCP server on {}:{} (TT-MB-1, word order {})", options_.address,
                 bound_port_, to_string(options_.word_order));
  }

  void start_rtu(int fd) { loop_.start_rtu(fd, options_.unit_id, "turntable server"); }

  void stop() noexcept { loop_.stop(); }

  // ---- fault injection and inspection (any thread) ----
  void set_emergency_stop(bool active) {
    std::lock_guard lock(mutex_);
    estop_ = active;
    with_model([&] {
      if (active) trip_locked(kFaultEstop, -1, "emergency stop");
      refresh_locked();
    });
  }
  void inject_following_error(int axis) {
    std::lock_guard lock(mutex_);
    with_model([&] { trip_locked(kFaultFollowing, axis, "following error (injected)"); });
  }
  void inject_amplifier_fault() {
    std::lock_guard lock(mutex_);
    with_model([&] { trip_locked(kFaultAmplifier, -1, "amplifier fault (injected)"); });
  }
  void set_drills(const ControllerDrills& drills) {
    std::lock_guard lock(mutex_);
    options_.drills = drills;
    busy_left_ = drills.busy_count;
  }
  std::vector<std::uint16_t> registers() const {
    std::lock_guard lock(mutex_);
    return {mapping_->tab_registers, mapping_->tab_registers + kRegisterCount};
  }
  int fault_code() const {
    std::lock_guard lock(mutex_);
    return fault_code_;
  }
  bool remote_enabled() const {
    std::lock_guard lock(mutex_);
    return enabled_;
  }

  ModelAccess access_;
  TurntableServerOptions options_;
  mutable std::mutex mutex_;  // server state and the register mapping
  std::atomic<double> response_delay_s_{0};
  std::atomic<bool> drop_{false};
  std::atomic<std::uint64_t> writes_{0};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> executes_{0};
  std::atomic<std::uint64_t> reboots_{0};
  int bound_port_ = 0;

 private:
  // The loop's turn: the scheduled drills, the registers' refresh, the end of a reboot.
  void tick() override {
    std::lock_guard lock(mutex_);
    with_model([&] {
      run_scheduled_drills_locked();
      refresh_locked();
    });
    if (down_until_ && WallClock::now() >= *down_until_) {
      down_until_.reset();
      // Back from a half-open reboot: the old connections are unknown to the new stack.
      loop_.reset_silent_hosts();
      spdlog::warn("sim table: back after the reboot (power-up state, remote control off)");
    }
  }

  bool down() const override {
    std::lock_guard lock(mutex_);
    return down_until_.has_value();
  }

  // The drills scheduled at model time (ControllerDrills::*_at_s), each once.
  void run_scheduled_drills_locked() {
    const ControllerDrills& d = options_.drills;
    auto due = [&](double at_s, bool& done) {
      if (done || at_s < 0 || t_ < at_s) return false;
      return done = true;
    };
    if (due(d.fault_at_s, fault_fired_))
      trip_locked(kFaultAmplifier, -1, "amplifier fault (drill)");
    if (due(d.estop_at_s, estop_fired_)) {
      estop_ = true;
      trip_locked(kFaultEstop, -1, "emergency stop (drill)");
    }
    if (due(d.reboot_at_s, reboot_fired_)) reboot_locked(false);
    if (due(d.half_open_at_s, half_open_fired_)) reboot_locked(true);
  }

  // Power-up values, remote control off, axes stopped; the connections reset (RST) or, half-open,
  // left silent until the controller is back.
  void reboot_locked(bool half_open) {
    model_->stop_all(t_);
    enabled_ = false;
    fault_code_ = 0;
    axis_fault_ = {};
    dirty_ = {};
    settle_ = {};
    std::fill(mapping_->tab_registers, mapping_->tab_registers + kRegisterCount, 0);
    down_until_ = WallClock::now() + std::chrono::duration_cast<WallClock::duration>(
                                         std::chrono::duration<double>(options_.drills.reboot_s));
    loop_.drop_hosts(half_open);
    ++reboots_;
    spdlog::warn("sim table: rebooting ({}), {} s",
                 half_open ? "connections left half-open" : "connections reset",
                 options_.drills.reboot_s);
    scan_locked();
  }

  void handle(modbus_t* ctx, const std::uint8_t* q, int len) override {
    ctx_ = ctx;
    ++requests_;
    if (drop_) return;
    if (const double delay = reply_delay_s(); delay > 0)
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    const int hl = modbus_get_header_length(ctx_);
    const int function = q[hl];
    const int address = (q[hl + 1] << 8) | q[hl + 2];
    std::lock_guard lock(mutex_);
    with_model([&] { answer_locked(q, len, hl, function, address); });
  }

  // The slow-response option, the drill's one-in-N late reply and its jitter.
  double reply_delay_s() {
    std::lock_guard lock(mutex_);
    const ControllerDrills& d = options_.drills;
    double delay = response_delay_s_;
    ++replies_;
    if (d.late_every > 0 && replies_ % static_cast<std::uint64_t>(d.late_every) == 0)
      delay += d.late_s;
    if (d.jitter_s > 0) delay += std::uniform_real_distribution<double>(0, d.jitter_s)(rng_);
    return delay;
  }

  void answer_locked(const std::uint8_t* q, int len, int hl, int function, int address) {
    refresh_locked();
    int exception = 0;
    bool lose_reply = false;
    switch (function) {
      case MODBUS_FC_READ_HOLDING_REGISTERS: {
        const int count = (q[hl + 3] << 8) | q[hl + 4];
        if (count < 1 || count > MODBUS_MAX_READ_REGISTERS) {
          exception = kExIllegalValue;
          break;
        }
        for (int a = address; a < address + count && exception == 0; ++a)
          if (!readable(a)) exception = kExIllegalAddress;
        break;
      }
      case MODBUS_FC_WRITE_SINGLE_REGISTER: {
        lose_reply = lose_this_write();
        const std::uint16_t value = static_cast<std::uint16_t>((q[hl + 3] << 8) | q[hl + 4]);
        exception = apply_write_locked(address, &value, 1);
        break;
      }
      case MODBUS_FC_WRITE_MULTIPLE_REGISTERS: {
        lose_reply = lose_this_write();
        const int count = (q[hl + 3] << 8) | q[hl + 4];
        const int bytes = q[hl + 5];
        if (count < 1 || count > MODBUS_MAX_WRITE_REGISTERS || bytes != 2 * count ||
            hl + 6 + bytes > len) {
          exception = kExIllegalValue;
          break;
        }
        std::vector<std::uint16_t> values(static_cast<std::size_t>(count));
        for (int i = 0; i < count; ++i)
          values[static_cast<std::size_t>(i)] =
              static_cast<std::uint16_t>((q[hl + 6 + 2 * i] << 8) | q[hl + 7 + 2 * i]);
        exception = apply_write_locked(address, values.data(), count);
        break;
      }
      default:
        exception = kExIllegalFunction;
    }
    if (exception != 0) {
      modbus_reply_exception(ctx_, q, exception);
      return;
    }
    if (lose_reply) {
      spdlog::debug("sim table: write to register {} executed, its reply lost (drill)", address);
    } else {
      modbus_reply(ctx_, q, len, mapping_.get());
    }
    mapping_->tab_registers[kCommand] = 0;  // the command register reads 0
  }

  // Counts a write; true for the drill's every N-th, which is executed but not answered.
  bool lose_this_write() {
    const std::uint64_t n = ++writes_;
    const int every = options_.drills.lose_write_reply_every;
    return every > 0 && n % static_cast<std::uint64_t>(every) == 0;
  }

  float f32(const std::uint16_t* words) const {
    return decode_f32(std::span<const std::uint16_t, 2>(words, 2), options_.word_order);
  }

  // Validity of an axis value against the table's limits (exception 3 when not).
  bool valid_axis_value(int axis, int offset, float v) const {
    const auto& lim = model_->limits()[static_cast<std::size_t>(axis)];
    if (!std::isfinite(v)) return false;
    switch (offset) {
      case kTargetPos:
        return v >= 0 && v < 360;
      case kTargetRate:
        return std::abs(v) <= lim.max_rate_dps;
      case kMaxRate:
        return v > 0 && v <= lim.max_rate_dps;
      case kAccel:
        return v > 0 && v <= lim.max_accel_dps2;
      default:
        return true;
    }
  }

  int apply_write_locked(int address, const std::uint16_t* values, int count) {
    for (int a = address; a < address + count; ++a)
      if (!writable(a)) return kExIllegalAddress;
    std::array<std::uint16_t, kRegisterCount> image{};
    std::copy(mapping_->tab_registers, mapping_->tab_registers + kRegisterCount, image.begin());
    for (int i = 0; i < count; ++i) image[static_cast<std::size_t>(address + i)] = values[i];
    auto written = [&](int a) { return a >= address && a < address + count; };
    if (const int e = busy_or_failing_locked(written, image); e != 0) return e;
    std::array<bool, 3> touched{};
    for (int k = 0; k < 3; ++k) {
      const int base = axis_base(k);
      if (written(base + kMode)) {
        touched[static_cast<std::size_t>(k)] = true;
        const int mode = image[static_cast<std::size_t>(base + kMode)];
        if (mode != 0 && mode != 1) return kExIllegalValue;
      }
      for (int off : {kTargetPos, kTargetRate, kMaxRate, kAccel}) {
        const bool lo = written(base + off), hi = written(base + off + 1);
        if (!lo && !hi) continue;
        touched[static_cast<std::size_t>(k)] = true;
        // Half a float (two single writes) is checked at execute, when both halves are there.
        if (lo && hi &&
            !valid_axis_value(k, off, f32(&image[static_cast<std::size_t>(base + off)])))
          return kExIllegalValue;
      }
    }
    int command = 0;
    if (written(kCommand)) {
      command = image[kCommand];
      if (const int e = check_command_locked(command, image); e != 0) return e;
    }
    if (written(kHeartbeat) && image[kHeartbeat] != mapping_->tab_registers[kHeartbeat])
      last_heartbeat_change_ = std::chrono::steady_clock::now();
    std::copy(image.begin(), image.end(), mapping_->tab_registers);
    for (int k = 0; k < 3; ++k)
      if (touched[static_cast<std::size_t>(k)]) dirty_[static_cast<std::size_t>(k)] = true;
    if (command != 0) run_command_locked(command);
    refresh_locked();
    return 0;
  }

  // The drills' exception 6 on enable and mode writes (while busy_left_ lasts), 4 on enable.
  template <class Written>
  int busy_or_failing_locked(const Written& written,
                             const std::array<std::uint16_t, kRegisterCount>& image) {
    const bool enable = written(kCommand) && image[kCommand] == kCmdEnable;
    bool mode = false;
    for (int k = 0; k < 3; ++k) mode = mode || written(axis_base(k) + kMode);
    if (enable && options_.drills.enable_fails) return kExDeviceFailure;
    if ((enable || mode) && busy_left_ > 0) {
      --busy_left_;
      return kExBusy;
    }
    return 0;
  }

  int check_command_locked(int command,
                           const std::array<std::uint16_t, kRegisterCount>& image) const {
    switch (command) {
      case 1:
        return estop_ || fault_code_ != 0 ? kExDeviceFailure : 0;  // enable
      case 2:
      case 3:
        return 0;  // disable, stop all
      case 4:
        return estop_ ? kExDeviceFailure : 0;  // clear fault
      case 5: {                                // execute
        if (!enabled_ || fault_code_ != 0) return kExDeviceFailure;
        for (int k = 0; k < 3; ++k) {
          if (!dirty_[static_cast<std::size_t>(k)] && !dirty_pending(k, image)) continue;
          const int base = axis_base(k);
          const bool rate_mode = image[static_cast<std::size_t>(base + kMode)] == 1;
          const std::vector<int> needed = rate_mode
                                              ? std::vector<int>{kTargetRate, kAccel}
                                              : std::vector<int>{kTargetPos, kMaxRate, kAccel};
          for (int off : needed)
            if (!valid_axis_value(k, off, f32(&image[static_cast<std::size_t>(base + off)])))
              return kExIllegalValue;
        }
        return 0;
      }
      default:
        return kExIllegalValue;
    }
  }

  // An axis whose registers differ in `image` from the mapping (written in the same request).
  bool dirty_pending(int k, const std::array<std::uint16_t, kRegisterCount>& image) const {
    const int base = axis_base(k);
    for (int a = base; a < base + kActualPos; ++a)
      if (image[static_cast<std::size_t>(a)] != mapping_->tab_registers[a]) return true;
    return false;
  }

  void run_command_locked(int command) {
    const double t = t_;
    const std::uint16_t* regs = mapping_->tab_registers;
    switch (command) {
      case 1:
        enabled_ = true;
        last_heartbeat_change_ = std::chrono::steady_clock::now();
        spdlog::info("sim table: remote control enabled");
        break;
      case 2:
        model_->stop_all(t);
        dirty_ = {};
        if (enabled_) spdlog::info("sim table: remote control disabled");
        enabled_ = false;
        break;
      case 3:
        model_->stop_all(t);
        dirty_ = {};
        break;
      case 4:
        if (fault_code_ != 0) spdlog::info("sim table: fault {} cleared", fault_code_);
        fault_code_ = 0;
        axis_fault_ = {};
        break;
      case 5:
        ++executes_;
        for (int k = 0; k < 3; ++k) {
          if (!dirty_[static_cast<std::size_t>(k)]) continue;
          const int base = axis_base(k);
          // A new profile: it will ring down again once it ends (position mode).
          settle_[static_cast<std::size_t>(k)] = {regs[base + kMode] != 1, std::nullopt};
          const double accel = f32(&regs[base + kAccel]);
          try {
            if (regs[base + kMode] == 1)
              model_->set_rate(k, f32(&regs[base + kTargetRate]), accel, t);
            else
              model_->move_to(k, f32(&regs[base + kTargetPos]), f32(&regs[base + kMaxRate]), accel,
                              t);
          } catch (const Error& e) {
            spdlog::error("sim table: execute axis {}: {}", k, e.what());
          }
        }
        dirty_ = {};
        break;
      default:
        break;
    }
  }

  void trip_locked(int code, int axis, const char* what) {
    model_->stop_all(t_);
    fault_code_ = code;
    if (axis >= 0 && axis < 3) axis_fault_[static_cast<std::size_t>(axis)] = true;
    enabled_ = false;
    dirty_ = {};
    spdlog::warn("sim table: {}: all axes stopped, remote control disabled, fault {}", what, code);
    refresh_locked();
  }

  // The watchdog at every call; the status and actual values once per scan (every call when the
  // scan is 0), so a command's effect shows at the next scan as on a real controller.
  void refresh_locked() {
    if (enabled_ &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_heartbeat_change_)
                .count() > options_.watchdog_s)
      trip_locked(kFaultWatchdog, -1, "watchdog expired (no heartbeat change)");
    const double scan_s = options_.drills.scan_s;
    if (scan_s > 0 && last_scan_ && seconds_since(*last_scan_) < scan_s) return;
    last_scan_ = WallClock::now();
    scan_locked();
  }

  // What the controller reports of an axis: the model's motion, and after a position profile
  // ends the drill's ring-down (overshoot_deg decaying over settle_s) before in-position.
  sim::AxisState reported_axis_locked(int k) {
    sim::AxisState s = model_->axis(k, t_);
    const ControllerDrills& d = options_.drills;
    Settle& settle = settle_[static_cast<std::size_t>(k)];
    if (!settle.armed || d.settle_s <= 0 || !s.in_position) return s;
    if (!settle.since) settle.since = WallClock::now();
    const double x = seconds_since(*settle.since) / d.settle_s;
    if (x >= 1) {
      settle.armed = false;
      return s;
    }
    constexpr double kPi = 3.14159265358979323846;
    constexpr double kDecay = 4.0, kHalfCycles = 3.0;  // rings 1.5 times, down to 2 % of it
    const double envelope = d.overshoot_deg * std::exp(-kDecay * x);
    s.angle_deg =
        std::fmod(s.angle_deg + envelope * std::cos(kHalfCycles * kPi * x) + 360.0, 360.0);
    s.rate_dps = -envelope / d.settle_s *
                 (kDecay * std::cos(kHalfCycles * kPi * x) +
                  kHalfCycles * kPi * std::sin(kHalfCycles * kPi * x));
    s.in_position = false;
    s.moving = true;
    return s;
  }

  void scan_locked() {
    std::uint16_t* regs = mapping_->tab_registers;
    bool all_in_position = true, any_moving = false;
    for (int k = 0; k < 3; ++k) {
      const sim::AxisState s = reported_axis_locked(k);
      const int base = axis_base(k);
      const auto pos = encode_f32(static_cast<float>(s.angle_deg), options_.word_order);
      const auto rate = encode_f32(static_cast<float>(s.rate_dps), options_.word_order);
      regs[base + kActualPos] = pos[0];
      regs[base + kActualPos + 1] = pos[1];
      regs[base + kActualRate] = rate[0];
      regs[base + kActualRate + 1] = rate[1];
      const bool fault = axis_fault_[static_cast<std::size_t>(k)];
      regs[base + kAxisStatus] = static_cast<std::uint16_t>((s.in_position ? 1 : 0) |
                                                            (s.moving ? 2 : 0) | (fault ? 8 : 0));
      all_in_position = all_in_position && s.in_position;
      any_moving = any_moving || s.moving;
    }
    const bool fault = fault_code_ != 0;
    const bool ready = !estop_ && !fault;
    regs[kStatus] = static_cast<std::uint16_t>((ready ? 1 : 0) | (all_in_position ? 2 : 0) |
                                               (any_moving ? 4 : 0) | (fault ? 8 : 0) |
                                               (estop_ ? 16 : 0) | (enabled_ ? 32 : 0));
    regs[kFault] = static_cast<std::uint16_t>(fault_code_);
    regs[kCommand] = 0;
    regs[kAxisCountReg] = 3;
    regs[kFirmware] = static_cast<std::uint16_t>(options_.firmware_version);
  }

  sim::TurntableModel* model_ = nullptr;  // set inside with_model()
  double t_ = 0;
  modbus::Mapping mapping_;
  modbus_t* ctx_ = nullptr;  // the request's context, while handle() answers it
  bool enabled_ = false;
  bool estop_ = false;
  int fault_code_ = 0;
  std::array<bool, 3> axis_fault_{};
  std::array<bool, 3> dirty_{};
  std::chrono::steady_clock::time_point last_heartbeat_change_;
  // Drills.
  struct Settle {
    bool armed = false;                          // a position profile that has not rung down yet
    std::optional<WallClock::time_point> since;  // when its profile ended
  };
  std::array<Settle, 3> settle_{};
  std::optional<WallClock::time_point> last_scan_;
  std::optional<WallClock::time_point> down_until_;  // rebooting until then
  std::mt19937_64 rng_;
  std::uint64_t replies_ = 0;
  int busy_left_ = options_.drills.busy_count;
  bool fault_fired_ = false, estop_fired_ = false, reboot_fired_ = false, half_open_fired_ = false;
  // Last: stopped (its destructor joins the thread) before the members it calls into go.
  modbus::ServerLoop loop_{*this, {kPollUs, false, "sim table"}};
};

TurntableServer::TurntableServer(ModelAccess access, TurntableServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(access), std::move(options))) {}

TurntableServer::TurntableServer(sim::TurntableModel& model, std::function<double()> model_time_s,
                                 TurntableServerOptions options)
    : impl_(std::make_unique<Impl>(
          [this, &model, time = std::move(model_time_s)](const ModelFunction& f) {
            std::lock_guard lock(model_mutex_);
            f(model, time());
          },
          std::move(options))) {}
TurntableServer::~TurntableServer() = default;

void TurntableServer::start_tcp() { impl_->start_tcp(); }
void TurntableServer::start_rtu(int fd) { impl_->start_rtu(fd); }
void TurntableServer::stop() noexcept { impl_->stop(); }
int TurntableServer::port() const noexcept { return impl_->bound_port_; }
std::mutex& TurntableServer::model_mutex() noexcept { return model_mutex_; }
void TurntableServer::set_emergency_stop(bool active) { impl_->set_emergency_stop(active); }
void TurntableServer::inject_following_error(int axis) { impl_->inject_following_error(axis); }
void TurntableServer::inject_amplifier_fault() { impl_->inject_amplifier_fault(); }
void TurntableServer::set_response_delay(double delay_s) { impl_->response_delay_s_ = delay_s; }
void TurntableServer::set_drop_responses(bool drop) { impl_->drop_ = drop; }
void TurntableServer::set_drills_for_test(const ControllerDrills& drills) {
  impl_->set_drills(drills);
}
std::vector<std::uint16_t> TurntableServer::registers() const { return impl_->registers(); }
std::uint64_t TurntableServer::write_requests() const noexcept { return impl_->writes_; }
std::uint64_t TurntableServer::requests() const noexcept { return impl_->requests_; }
std::uint64_t TurntableServer::executes() const noexcept { return impl_->executes_; }
std::uint64_t TurntableServer::reboots() const noexcept { return impl_->reboots_; }
int TurntableServer::fault_code() const { return impl_->fault_code(); }
bool TurntableServer::remote_enabled() const { return impl_->remote_enabled(); }

}  // namespace hilt::turntable_sim
