#pragma once
// The simulated rig in virtual time: a site, the turntable, and on it the reference unit of ICD
// RINS-SER-1 (gimbals, IMU, encoders, navigation computer), deterministic for a seed.
//
// Time: navigation cycle j covers [jT, (j+1)T], T = 5 ms; it integrates the sensor increments of
// that interval and its NAV frame (counter = counter_start + j) carries the state at (j+1)T.
// now() is the end of the last cycle run; commands (receive, turntable calls) act at now().
//
// The asynchronies are physics, never added to an output: the encoder reading of cycle j is the
// true gimbal angle at (j+1)T + dt_ge, and the accelerometer increment is the integral of the true
// specific force over [jT - dt_ga, (j+1)T - dt_ga]. SET_COMPENSATION acts inside the navigation
// computation only (the navigation reads its encoders dt_comp later than the reported reading, as
// a unit that shifts its latch strobe; the accelerometer increment advanced by extrapolation);
// the reported encoder counts stay raw.
//
// Not thread-safe: see SharedWorld for use from several threads.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "rins_io/byte_sink.hpp"
#include "rins_io/messages.hpp"
#include "rins_io/stream_parser.hpp"
#include "sim/gimbal_model.hpp"
#include "sim/nav_computer.hpp"
#include "sim/random.hpp"
#include "sim/rotations.hpp"
#include "sim/true_motion.hpp"
#include "sim/turntable_model.hpp"
#include "sim/world_config.hpp"

namespace hilt::sim {

class World {
 public:
  static constexpr double kCycleS = 1.0 / rins_io::kNavRateHz;

  // Validates the config (hilt::InputError naming the field).
  explicit World(const WorldConfig& config);
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Runs every cycle that ends at or before t_s and delivers the bytes (queued ACKs first).
  void advance_to(double t_s, rins_io::ByteSink& sink);
  // Bytes from the host, in chunks of any size: each complete command frame is executed at now()
  // and its ACK queued for the stream. Frames with a bad CRC are ignored, as the unit would.
  void receive(std::span<const std::uint8_t> bytes);
  // One command through the same byte path (encoded, then received); returns the ACK result.
  rins_io::AckResult command(const rins_io::Command& command);

  double now() const noexcept { return static_cast<double>(cycles_) * kCycleS; }
  std::uint64_t cycles() const noexcept { return cycles_; }

  // The turntable the unit stands on: commands take effect at the time given (use now()).
  TurntableModel& turntable() noexcept { return table_; }
  const TurntableModel& turntable() const noexcept { return table_; }
  const GimbalModel& gimbals() const noexcept { return gimbals_; }
  const TrueMotion& truth() const noexcept { return motion_; }
  const NavComputer& nav() const noexcept { return nav_; }
  const WorldConfig& config() const noexcept { return config_; }
  const rins_io::NavFrame& last_nav_frame() const noexcept { return last_nav_; }
  const SchemeParams& scheme() const noexcept { return scheme_; }
  // SET_COMPENSATION values in effect (encoder delay, accelerometer delay), seconds.
  std::array<double, 2> compensation_s() const noexcept { return {comp_ge_s_, comp_ga_s_}; }
  // Gyro biases (rad/s) and accelerometer biases (m/s^2) as drawn, IMU frame.
  const Eigen::Vector3d& gyro_bias_rps() const noexcept { return gyro_bias_rps_; }
  const Eigen::Vector3d& accel_bias_mps2() const noexcept { return accel_bias_mps2_; }

 private:
  struct CommandHandler : rins_io::FrameHandler {
    explicit CommandHandler(World& w) : world(w) {}
    void on_frame(const rins_io::RawFrame& frame) override;
    World& world;
  };

  // The IMU's increments of one cycle, errors included.
  struct Increments {
    Eigen::Vector3d dtheta;  // rad
    Eigen::Vector3d dv;      // m/s
  };
  struct EncoderCounts {
    std::uint32_t inner, outer;
  };

  rins_io::AckResult execute(std::uint8_t id, std::span<const std::uint8_t> payload);
  void reset_navigation(double lat_rad, double lon_rad, double height_m);
  // One navigation cycle, in the order below (which fixes the random streams' sequence).
  void run_cycle();
  Increments sense_imu(double t0, double t1);
  EncoderCounts read_encoders(double t1);
  Eigen::Matrix3d navigate(const Increments& inc, const EncoderCounts& reported, double t1);
  void fill_nav_frame(const Eigen::Matrix3d& C_b_n, const EncoderCounts& counts, double t1);
  void send_frames(const Increments& inc);
  void emit(std::size_t frame_start);  // link faults on the bytes from frame_start on
  // The encoder readings of instant t (the true angles dt_ge later) through the given models.
  EncoderCounts encoders_at(double t, EncoderModel& inner, EncoderModel& outer) const;

  WorldConfig config_;
  TurntableModel table_;
  GimbalModel gimbals_;
  TrueMotion motion_;
  NavComputer nav_;
  EncoderModel inner_encoder_, outer_encoder_;
  // The same encoders read by the navigation at the compensated instant (their own direction
  // memory: hysteresis switches where the motion at that instant turns).
  EncoderModel nav_inner_encoder_, nav_outer_encoder_;
  CachedSinCos nav_inner_trig_, nav_outer_trig_;  // of the angles the navigation reads
  Random noise_rng_;
  Random link_rng_;

  Eigen::Vector3d gyro_bias_rps_, accel_bias_mps2_;
  Eigen::Vector3d gyro_scale_, accel_scale_;  // 1 + scale factor error
  double gyro_sigma_rad_ = 0.0, accel_sigma_mps_ = 0.0;

  std::uint64_t cycles_ = 0;
  SchemeParams scheme_{};
  double comp_ge_s_ = 0.0, comp_ga_s_ = 0.0;
  Eigen::Vector3d prev_dv_ = Eigen::Vector3d::Zero();
  bool have_prev_dv_ = false;

  rins_io::NavFrame last_nav_{};
  std::vector<std::uint8_t> out_;
  double bits_to_next_error_ = 0.0;

  CommandHandler handler_{*this};
  std::unique_ptr<rins_io::StreamParser> parser_;
  rins_io::AckResult last_ack_ = rins_io::AckResult::kOk;
};

}  // namespace hilt::sim
