// hilt sim: the simulated rig as separate hardware (the unit on a pseudo-terminal or a TCP port,
// paced to the wall clock times --time-scale), or a capture at full speed (--capture FILE).
//
// Structure (room for the turntable's Modbus server of issue 5): the World lives in a
// sim::SharedWorld; the unit's link loop below (one thread: poll, advance, write) takes the
// world's mutex for each step; another server runs in its own thread next to it and commands
// the turntable between steps with shared.with_world([&](sim::World& w) { ... w.now() ... }).
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "harness/cli/command.hpp"
#include "sim/capture_program.hpp"
#include "sim/shared_world.hpp"
#include "turntable/sim/turntable_server.hpp"

namespace hilt::harness {
namespace {

struct SimOptions {
  // Errors and delays.
  double encoder_delay_s = 0, accel_delay_s = 0;
  bool ideal = false;
  std::optional<double> hysteresis_deg, outer_hysteresis_deg;
  std::string encoder_harmonic, outer_encoder_harmonic;
  std::string gyro_bias_dph, gyro_scale_ppm, accel_bias_ug, accel_scale_ppm;
  std::optional<double> gyro_arw_dpsh, accel_vrw_ug_rhz;
  bool fixed_bias_signs = false;
  std::string initial_attitude_error_arcsec;
  std::uint64_t seed = 1;
  double lat_deg = 40.0, lon_deg = 116.0, height_m = 50.0;
  double table_zero_azimuth_deg = 0.0;
  bool imu_frames = false;
  std::uint32_t counter_start = 0;
  double bit_error_rate = 0.0, drop_rate = 0.0;
  // Capture.
  std::string capture_path;
  std::string rates = "1,6,12";
  int cycles = 4;
  double outer_rate_dps = 30.0, outer_angle_deg = 180.0;
  double rest_before_s = 10.0, gap_s = 5.0, rest_after_s = 10.0;
  std::string compensate;
  // Serving.
  bool rins_pty = false;
  std::optional<int> rins_tcp_port;
  // The turntable's Modbus TCP server (issue 5; turntable/turntable_server.hpp).
  std::optional<int> modbus_port;
  std::string modbus_bind = "127.0.0.1";
  std::string modbus_word_order = "ABCD";
  double modbus_response_delay_s = 0.0;
  std::string pty_link;
  double time_scale = 1.0;
  std::optional<double> duration_s;
};

std::vector<double> parse_list(const std::string& text, const std::string& option,
                               std::size_t min_n, std::size_t max_n) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw InputError(option + ": '" + item + "' is not a number (in '" + text + "')");
    }
  }
  if (values.size() < min_n || values.size() > max_n) {
    std::ostringstream os;
    os << option << ": expected " << min_n;
    if (max_n != min_n) os << " to " << max_n;
    os << " comma-separated values, got '" << text << "'";
    throw InputError(os.str());
  }
  return values;
}

// One value for all three axes, or three values x,y,z.
std::array<double, 3> parse_axes(const std::string& text, const std::string& option) {
  const std::vector<double> v = parse_list(text, option, 1, 3);
  if (v.size() == 2)
    throw InputError(option + ": give one value or three (x,y,z), got '" + text + "'");
  return v.size() == 1 ? std::array<double, 3>{v[0], v[0], v[0]}
                       : std::array<double, 3>{v[0], v[1], v[2]};
}

sim::WorldConfig build_config(const SimOptions& o) {
  sim::WorldConfig c;
  c.site = {o.lat_deg, o.lon_deg, o.height_m};
  if (o.ideal) c.make_ideal();
  c.encoder_delay_s = o.encoder_delay_s;
  c.accel_delay_s = o.accel_delay_s;
  if (o.hysteresis_deg) c.inner_encoder.hysteresis_deg = *o.hysteresis_deg;
  if (o.outer_hysteresis_deg) c.outer_encoder.hysteresis_deg = *o.outer_hysteresis_deg;
  auto harmonic = [](const std::string& text, const char* option, sim::EncoderErrors& e) {
    if (text.empty()) return;
    const std::vector<double> v = parse_list(text, option, 1, 2);
    e.harmonic_amp_deg = v[0];
    e.harmonic_phase_deg = v.size() > 1 ? v[1] : 0.0;
  };
  harmonic(o.encoder_harmonic, "--encoder-harmonic", c.inner_encoder);
  harmonic(o.outer_encoder_harmonic, "--outer-encoder-harmonic", c.outer_encoder);
  if (!o.gyro_bias_dph.empty()) c.imu.gyro_bias_dph = parse_axes(o.gyro_bias_dph, "--gyro-bias");
  if (!o.gyro_scale_ppm.empty())
    c.imu.gyro_scale_ppm = parse_axes(o.gyro_scale_ppm, "--gyro-scale");
  if (!o.accel_bias_ug.empty()) c.imu.accel_bias_ug = parse_axes(o.accel_bias_ug, "--accel-bias");
  if (!o.accel_scale_ppm.empty()) {
    c.imu.accel_scale_ppm = parse_axes(o.accel_scale_ppm, "--accel-scale");
  }
  if (o.gyro_arw_dpsh) c.imu.gyro_arw_dpsh = *o.gyro_arw_dpsh;
  if (o.accel_vrw_ug_rhz) c.imu.accel_vrw_ug_rhz = *o.accel_vrw_ug_rhz;
  if (o.fixed_bias_signs) c.imu.random_bias_signs = false;
  if (!o.initial_attitude_error_arcsec.empty()) {
    const std::vector<double> v =
        parse_list(o.initial_attitude_error_arcsec, "--initial-attitude-error", 3, 3);
    c.initial_attitude_error_arcsec = {v[0], v[1], v[2]};
  }
  c.seed = o.seed;
  c.table_zero_azimuth_deg = o.table_zero_azimuth_deg;
  c.imu_frames = o.imu_frames;
  c.counter_start = o.counter_start;
  c.link.bit_error_rate = o.bit_error_rate;
  c.link.frame_drop_rate = o.drop_rate;
  c.validate();
  return c;
}

// ---- capture at full speed ---------------------------------------------------------------------

int run_capture_mode(const SimOptions& o, const sim::WorldConfig& config) {
  sim::CaptureProgram program;
  program.inner_rates_dps = parse_list(o.rates, "--rates", 1, 64);
  program.cycles = o.cycles;
  program.outer_rate_dps = o.outer_rate_dps;
  program.outer_angle_deg = o.outer_angle_deg;
  program.rest_before_s = o.rest_before_s;
  program.gap_s = o.gap_s;
  program.rest_after_s = o.rest_after_s;
  if (!o.compensate.empty()) {
    const std::vector<double> v = parse_list(o.compensate, "--compensate", 2, 2);
    program.compensation_s = std::array<double, 2>{v[0], v[1]};
  }
  program.validate();
  auto world = std::make_unique<sim::World>(config);
  sim::FileSink file(o.capture_path);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::CaptureSummary summary =
      sim::run_capture(*world, program, file, [](double t, double total) {
        spdlog::debug("capture: {:.0f} of {:.0f} s of rig time", t, total);
      });
  file.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("capture: {} ({} bytes, {} cycles, {:.1f} s of rig time in {:.2f} s)",
               o.capture_path, file.bytes(), summary.cycles, summary.duration_s, wall);
  for (const sim::SchemeRun& s : summary.schemes) {
    std::cout << "scheme inner_rate_dps=" << s.inner_rate_dps << " t_start_s=" << s.t_start_s
              << " t_end_s=" << s.t_end_s << '\n';
  }
  return kExitOk;
}

// ---- the unit as separate hardware -------------------------------------------------------------

struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  Fd(Fd&& other) noexcept : fd(std::exchange(other.fd, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      reset();
      fd = std::exchange(other.fd, -1);
    }
    return *this;
  }
  ~Fd() { reset(); }
  void reset() noexcept {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  explicit operator bool() const noexcept { return fd >= 0; }
};

[[noreturn]] void sys_error(const std::string& what) {
  throw Error(what + ": " + std::strerror(errno));
}

void set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) < 0) sys_error("fcntl O_NONBLOCK");
}

// The unit's side of the link: a pty master, or the one TCP client of a listening socket.
// Outgoing bytes wait in a bounded queue; when the reader does not keep up (or nobody is
// connected), bytes beyond the bound are dropped and counted, as on a real serial line.
class UnitLink {
 public:
  static constexpr std::size_t kMaxQueued = 1 << 16;  // about 3.5 s of NAV frames
  static constexpr double kMaxQueueScale = 256;       // caps the queue at 16 MiB

  // The bound holds about 3.5 s of *wall* time: at --time-scale X the stream is X times denser,
  // and a bound in bytes would let a host stall of 3.5/X s (70 ms at 50x: one fsync, a busy
  // CPU) lose frames that the real link, at X = 1, would have kept.
  void scale_queue_to(double time_scale) {
    max_queued_ = static_cast<std::size_t>(static_cast<double>(kMaxQueued) *
                                           std::clamp(time_scale, 1.0, kMaxQueueScale));
  }

  static UnitLink open_pty(const std::string& link_path) {
    UnitLink link;
    int master = -1, slave = -1;
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) < 0) sys_error("openpty");
    link.data_ = Fd(master);
    link.pty_slave_ = Fd(slave);  // kept open: the master never sees a hang-up between clients
    termios tio{};
    if (::tcgetattr(slave, &tio) == 0) {
      ::cfmakeraw(&tio);
      ::cfsetispeed(&tio, B460800);
      ::cfsetospeed(&tio, B460800);
      ::tcsetattr(slave, TCSANOW, &tio);
    }
    set_nonblocking(master);
    link.description_ = name;
    if (!link_path.empty()) {
      std::error_code ec;
      std::filesystem::remove(link_path, ec);
      std::filesystem::create_symlink(name, link_path, ec);
      if (ec)
        throw Error("cannot create the link " + link_path + " to " + name + ": " + ec.message());
      link.symlink_ = link_path;
    }
    return link;
  }

  static UnitLink open_tcp(int port) {
    UnitLink link;
    link.listen_ = Fd(::socket(AF_INET, SOCK_STREAM, 0));
    if (!link.listen_) sys_error("socket");
    const int one = 1;
    ::setsockopt(link.listen_.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::bind(link.listen_.fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      sys_error("--rins-tcp: cannot bind 127.0.0.1:" + std::to_string(port));
    }
    if (::listen(link.listen_.fd, 1) < 0) sys_error("listen");
    socklen_t len = sizeof addr;
    ::getsockname(link.listen_.fd, reinterpret_cast<sockaddr*>(&addr), &len);
    set_nonblocking(link.listen_.fd);
    link.description_ = "tcp:127.0.0.1:" + std::to_string(ntohs(addr.sin_port));
    return link;
  }

  UnitLink(UnitLink&&) noexcept = default;
  ~UnitLink() {
    if (!symlink_.empty()) {
      std::error_code ec;
      std::filesystem::remove(symlink_, ec);
    }
  }

  const std::string& description() const noexcept { return description_; }
  std::uint64_t dropped_bytes() const noexcept { return dropped_; }

  void queue(const std::vector<std::uint8_t>& bytes) {
    const std::size_t room = max_queued_ > pending() ? max_queued_ - pending() : 0;
    const std::size_t n = std::min(room, bytes.size());
    queued_.insert(queued_.end(), bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    dropped_ += bytes.size() - n;
  }

  // poll() entries for this link; returns how many were added.
  void add_pollfds(std::vector<pollfd>& fds) const {
    if (listen_) fds.push_back({listen_.fd, POLLIN, 0});
    if (data_) {
      fds.push_back({data_.fd, static_cast<short>(POLLIN | (pending() == 0 ? 0 : POLLOUT)), 0});
    }
  }

  // Accepts, reads (bytes to on_bytes) and writes what it can; never blocks.
  template <class OnBytes>
  void service(OnBytes&& on_bytes) {
    if (listen_) {
      const int client = ::accept(listen_.fd, nullptr, nullptr);
      if (client >= 0) {
        if (data_) spdlog::info("sim: new connection replaces the previous one");
        data_ = Fd(client);
        set_nonblocking(client);
        spdlog::info("sim: host connected on {}", description_);
      }
    }
    if (!data_) {
      dropped_ += pending();  // nobody connected: the bytes go nowhere
      queued_.clear();
      sent_ = 0;
      return;
    }
    std::uint8_t buffer[4096];
    for (;;) {
      const ssize_t n = ::read(data_.fd, buffer, sizeof buffer);
      if (n > 0) {
        on_bytes(std::span<const std::uint8_t>(buffer, static_cast<std::size_t>(n)));
        continue;
      }
      if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        if (listen_) {  // TCP client gone: wait for the next one
          spdlog::info("sim: host disconnected");
          data_.reset();
          return;
        }
      }
      break;
    }
    while (pending() != 0) {
      const ssize_t n = ::write(data_.fd, queued_.data() + sent_, pending());
      if (n <= 0) break;
      sent_ += static_cast<std::size_t>(n);
    }
    // Sent bytes leave the front once they are half the vector: amortised O(1) per byte, where an
    // erase per write would move the whole (up to 16 MiB) queue each time.
    if (sent_ == queued_.size()) {
      queued_.clear();
      sent_ = 0;
    } else if (sent_ > queued_.size() / 2) {
      queued_.erase(queued_.begin(), queued_.begin() + static_cast<std::ptrdiff_t>(sent_));
      sent_ = 0;
    }
  }

 private:
  UnitLink() = default;
  Fd listen_, data_, pty_slave_;
  std::string description_, symlink_;
  std::size_t pending() const noexcept { return queued_.size() - sent_; }

  std::vector<std::uint8_t> queued_;
  std::size_t sent_ = 0;  // bytes at the front of queued_ already written
  std::size_t max_queued_ = kMaxQueued;
  std::uint64_t dropped_ = 0;
};

int run_server_mode(const SimOptions& o, const sim::WorldConfig& config) {
  if (!(o.time_scale > 0.0) || !std::isfinite(o.time_scale) || o.time_scale > 10000.0) {
    throw InputError("--time-scale: must be within (0, 10000], got " +
                     std::to_string(o.time_scale));
  }
  if (o.duration_s && !(*o.duration_s > 0.0)) throw InputError("--duration: must be positive");
  sim::SharedWorld shared(config);
  UnitLink link =
      o.rins_tcp_port ? UnitLink::open_tcp(*o.rins_tcp_port) : UnitLink::open_pty(o.pty_link);
  link.scale_queue_to(o.time_scale);
  // The device path (or tcp:HOST:PORT) on stdout, as socat prints it; logs go to stderr.
  std::cout << link.description() << std::endl;
  spdlog::info("sim: unit on {}, time scale {}", link.description(), o.time_scale);
  // The turntable's Modbus server, in its own thread, commanding the world's turntable at w.now().
  std::unique_ptr<turntable::TurntableServer> modbus;
  if (o.modbus_port) {
    turntable::TurntableServerOptions so;
    so.address = o.modbus_bind;
    so.port = *o.modbus_port;
    so.word_order =
        o.modbus_word_order == "CDAB" ? turntable::WordOrder::kCDAB : turntable::WordOrder::kABCD;
    modbus = std::make_unique<turntable::TurntableServer>(
        [&shared](const turntable::ModelFunction& f) {
          shared.with_world([&](sim::World& w) { f(w.turntable(), w.now()); });
        },
        so);
    modbus->start_tcp();
    modbus->set_response_delay(o.modbus_response_delay_s);
    std::cout << "modbus:" << o.modbus_bind << ":" << modbus->port() << std::endl;
  }

  const ScopedStopSignals signals;

  sim::VectorSink out;
  const auto wall_start = std::chrono::steady_clock::now();
  std::vector<pollfd> fds;
  double rig_time = 0.0;
  while (signals.signal() == 0) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    rig_time = elapsed * o.time_scale;
    if (o.duration_s) rig_time = std::min(rig_time, *o.duration_s);
    shared.with_world([&](sim::World& w) { w.advance_to(rig_time, out); });
    if (!out.bytes().empty()) {
      link.queue(out.bytes());
      out.bytes().clear();
    }
    link.service([&](std::span<const std::uint8_t> bytes) {
      shared.with_world([&](sim::World& w) { w.receive(bytes); });
    });
    if (o.duration_s && rig_time >= *o.duration_s) break;
    fds.clear();
    link.add_pollfds(fds);
    // Wake at least once per navigation cycle of wall time (bounded to 1..5 ms).
    const int timeout_ms = std::clamp(static_cast<int>(5.0 / o.time_scale), 1, 5);
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) sys_error("poll");
  }
  // Last bytes out (best effort), then a summary.
  link.service([](std::span<const std::uint8_t>) {});
  const double t_end = shared.with_world([](sim::World& w) { return w.now(); });
  spdlog::info("sim: stopped{} at {:.3f} s of rig time; {} bytes dropped on the link",
               signals.signal() ? " by signal" : "", t_end, link.dropped_bytes());
  return kExitOk;
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<SimOptions>();
  sub.add_option("--encoder-delay", o->encoder_delay_s,
                 "gyro-encoder asynchrony dt_ge, s (encoder leads when positive; |S| <= 0.01)");
  sub.add_option("--accel-delay", o->accel_delay_s,
                 "gyro-accelerometer asynchrony dt_ga, s (accelerometer lags when positive)");
  sub.add_flag("--ideal", o->ideal,
               "every sensor error off (only the delays and quantisation remain); error options "
               "given as well still apply");
  sub.add_option("--hysteresis", o->hysteresis_deg,
                 "inner encoder hysteresis, deg: forward minus backward reading error");
  sub.add_option("--outer-hysteresis", o->outer_hysteresis_deg, "outer encoder hysteresis, deg");
  sub.add_option("--encoder-harmonic", o->encoder_harmonic,
                 "inner encoder first-harmonic error AMP_DEG[,PHASE_DEG]");
  sub.add_option("--outer-encoder-harmonic", o->outer_encoder_harmonic,
                 "outer encoder first-harmonic error AMP_DEG[,PHASE_DEG]");
  sub.add_option("--gyro-bias", o->gyro_bias_dph, "gyro bias deg/h: one value or x,y,z (0.005)");
  sub.add_option("--gyro-arw", o->gyro_arw_dpsh, "angle random walk deg/sqrt(h) (0.0005)");
  sub.add_option("--gyro-scale", o->gyro_scale_ppm, "gyro scale-factor error ppm: one or x,y,z");
  sub.add_option("--accel-bias", o->accel_bias_ug, "accelerometer bias ug: one or x,y,z (20)");
  sub.add_option("--accel-vrw", o->accel_vrw_ug_rhz, "velocity random walk ug/sqrt(Hz) (5)");
  sub.add_option("--accel-scale", o->accel_scale_ppm, "accelerometer scale-factor error ppm");
  sub.add_flag("--fixed-bias-signs", o->fixed_bias_signs,
               "use the bias values as given (default: each axis' sign drawn from the seed)");
  sub.add_option("--initial-attitude-error", o->initial_attitude_error_arcsec,
                 "navigation start error E,N,U arcsec (rotation vector of the computed frame)");
  sub.add_option("--seed", o->seed, "random seed (same seed, same bytes)");
  sub.add_option("--lat", o->lat_deg, "site latitude deg (40)");
  sub.add_option("--lon", o->lon_deg, "site longitude deg (116)");
  sub.add_option("--height", o->height_m, "site height m (50)");
  sub.add_option("--table-zero-azimuth", o->table_zero_azimuth_deg,
                 "azimuth of the turntable's zero, deg (0: the unit starts at East-North-Up)");
  sub.add_flag("--imu-frames", o->imu_frames, "also send the optional IMU frame each cycle");
  sub.add_option("--counter-start", o->counter_start, "cycle counter of the first frame");
  sub.add_option("--bit-error-rate", o->bit_error_rate, "link bit error rate (0)");
  sub.add_option("--drop-rate", o->drop_rate, "fraction of frames not sent (0)");

  sub.add_option("--capture", o->capture_path,
                 "write a capture FILE at full speed with no link, then exit");
  sub.add_option("--rates", o->rates, "capture: inner rates deg/s, comma-separated (1,6,12)");
  sub.add_option("--cycles", o->cycles, "capture: inner cycles per step (4)");
  sub.add_option("--outer-rate", o->outer_rate_dps, "capture: outer rate deg/s (30)");
  sub.add_option("--outer-angle", o->outer_angle_deg, "capture: outer angle deg (180)");
  sub.add_option("--rest-before", o->rest_before_s,
                 "capture: rest before the first scheme, s (10)");
  sub.add_option("--gap", o->gap_s, "capture: rest between schemes, s (5)");
  sub.add_option("--rest-after", o->rest_after_s, "capture: rest after the last scheme, s (10)");
  sub.add_option("--compensate", o->compensate,
                 "capture: send SET_COMPENSATION ENCODER_S,ACCEL_S before the first scheme");

  auto* pty = sub.add_flag("--rins-pty", o->rins_pty, "the unit on a pseudo-terminal (default)");
  auto* tcp = sub.add_option("--rins-tcp", o->rins_tcp_port,
                             "the unit on TCP PORT at 127.0.0.1 (0: any free port; printed)");
  pty->excludes(tcp);
  sub.add_option("--pty-link", o->pty_link, "also make PATH a symlink to the pty device");
  sub.add_option("--time-scale", o->time_scale, "rig seconds per wall second (1)");
  sub.add_option("--duration", o->duration_s, "stop after S seconds of rig time");
  sub.add_option("--modbus-port", o->modbus_port,
                 "serve the turntable over Modbus TCP (TT-MB-1) on PORT (0: any free port; printed "
                 "as modbus:ADDR:PORT)");
  sub.add_option("--modbus-bind", o->modbus_bind, "address of the Modbus server (127.0.0.1)");
  sub.add_option("--modbus-word-order", o->modbus_word_order,
                 "32-bit word order of the Modbus server: ABCD (default) or CDAB")
      ->check(CLI::IsMember({"ABCD", "CDAB"}));
  sub.add_option("--modbus-response-delay", o->modbus_response_delay_s,
                 "answer every Modbus request this late, s (fault drill)");

  return [o]() -> int {
    if (o->rins_tcp_port && (*o->rins_tcp_port < 0 || *o->rins_tcp_port > 65535)) {
      throw InputError("--rins-tcp: port must be within 0..65535");
    }
    if (o->modbus_port && (*o->modbus_port < 0 || *o->modbus_port > 65535)) {
      throw InputError("--modbus-port: port must be within 0..65535");
    }
    if (!(o->modbus_response_delay_s >= 0 && o->modbus_response_delay_s <= 60)) {
      throw InputError("--modbus-response-delay: must be within [0, 60] s");
    }
    const sim::WorldConfig config = build_config(*o);
    if (!o->capture_path.empty()) {
      if (o->rins_pty || o->rins_tcp_port) {
        throw InputError("--capture runs with no link: drop --rins-pty/--rins-tcp");
      }
      if (o->modbus_port) throw InputError("--capture runs with no link: drop --modbus-port");
      return run_capture_mode(*o, config);
    }
    return run_server_mode(*o, config);
  };
}

const RegisterCommand kRegister{
    {"sim", "the simulated rig: the unit on a pty or TCP port, or a capture at full speed", setup}};

}  // namespace
}  // namespace hilt::harness
