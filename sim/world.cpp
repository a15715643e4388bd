#include "sim/world.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "rins_io/byte_order.hpp"
#include "rins_io/codec.hpp"
#include "sim/rotations.hpp"

namespace hilt::sim {
namespace {

constexpr double kArcsecToRad = kDegToRad / 3600.0;
constexpr std::size_t kFlushBytes = 1 << 16;
constexpr std::uint64_t kForgetEveryCycles = 2000;
constexpr double kKeepHistoryS = 1.0;  // > the largest delay, for samples at shifted times

Eigen::Vector3d to_vector(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

Eigen::Matrix3d attitude_error(const std::array<double, 3>& error_arcsec) {
  const Eigen::Vector3d psi = to_vector(error_arcsec) * kArcsecToRad;
  return rotation_vector_to_quaternion(psi).toRotationMatrix();
}

bool finite_all(std::initializer_list<double> values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

World::World(const WorldConfig& config)
    : config_((config.validate(), config)),
      table_(config.table_limits, config.site.table_zero_azimuth_deg),
      motion_(table_, gimbals_, config.site),
      inner_encoder_(config.inner_encoder),
      outer_encoder_(config.outer_encoder),
      nav_inner_encoder_(config.inner_encoder),
      nav_outer_encoder_(config.outer_encoder),
      noise_rng_(config.seed),
      link_rng_(config.seed ^ 0x6C696E6B6C696E6Bull),
      parser_(std::make_unique<rins_io::StreamParser>(handler_)) {
  const ImuErrors& imu = config_.imu;
  Random sign_rng(config.seed ^ 0x7369676E73696773ull);
  Eigen::Vector3d gyro_sign(1, 1, 1), accel_sign(1, 1, 1);
  if (imu.random_bias_signs) {
    for (int i = 0; i < 3; ++i) gyro_sign[i] = sign_rng.uniform() < 0.5 ? -1.0 : 1.0;
    for (int i = 0; i < 3; ++i) accel_sign[i] = sign_rng.uniform() < 0.5 ? -1.0 : 1.0;
  }
  gyro_bias_rps_ = to_vector(imu.gyro_bias_dph).cwiseProduct(gyro_sign) * (kDegToRad / 3600.0);
  accel_bias_mps2_ =
      to_vector(imu.accel_bias_ug).cwiseProduct(accel_sign) * (1e-6 * kStandardGravity);
  gyro_scale_ = Eigen::Vector3d::Ones() + to_vector(imu.gyro_scale_ppm) * 1e-6;
  accel_scale_ = Eigen::Vector3d::Ones() + to_vector(imu.accel_scale_ppm) * 1e-6;
  // Random walks: white increments with sigma = N sqrt(T).
  gyro_sigma_rad_ = imu.gyro_arw_dpsh * kDegToRad / 60.0 * std::sqrt(kCycleS);
  accel_sigma_mps_ = imu.accel_vrw_ug_rhz * 1e-6 * kStandardGravity * std::sqrt(kCycleS);
  if (config_.link.bit_error_rate > 0) {
    bits_to_next_error_ =
        std::floor(std::log(1.0 - link_rng_.uniform()) / std::log1p(-config_.link.bit_error_rate));
  }
  out_.reserve(2 * kFlushBytes);
  reset_navigation(config_.site.lat_deg * kDegToRad, config_.site.lon_deg * kDegToRad,
                   config_.site.height_m);
}

void World::reset_navigation(double lat_rad, double lon_rad, double height_m) {
  const Eigen::Matrix3d C_u_n = motion_.C_u_n(now());
  nav_.reset(attitude_error(config_.initial_attitude_error_arcsec) * C_u_n, lat_rad, lon_rad,
             height_m);
}

void World::CommandHandler::on_frame(const rins_io::RawFrame& frame) {
  world.last_ack_ = world.execute(frame.id, frame.payload);
  rins_io::encode(rins_io::Ack{frame.id, world.last_ack_}, world.out_);
  world.emit(world.out_.size() - 8);
}

void World::receive(std::span<const std::uint8_t> bytes) { parser_->feed(bytes); }

rins_io::AckResult World::command(const rins_io::Command& command) {
  std::vector<std::uint8_t> frame;
  rins_io::encode(command, frame);
  last_ack_ = rins_io::AckResult::kUnknownCommand;
  receive(frame);
  return last_ack_;
}

rins_io::AckResult World::execute(std::uint8_t id, std::span<const std::uint8_t> payload) {
  using rins_io::AckResult;
  const int size = rins_io::payload_size(id);
  const bool is_command = id >= static_cast<std::uint8_t>(rins_io::MessageId::kSetScheme) &&
                          id <= static_cast<std::uint8_t>(rins_io::MessageId::kNavReset);
  if (!is_command || size < 0) return AckResult::kUnknownCommand;
  if (payload.size() != static_cast<std::size_t>(size)) return AckResult::kBadLength;
  rins_io::Message message;
  rins_io::decode(id, payload, message);
  const double t = now();
  const bool busy = gimbals_.busy(t);

  if (const auto* m = std::get_if<rins_io::SetScheme>(&message)) {
    if (busy) return AckResult::kBusy;
    const double inner = m->inner_rate_dps, outer = m->outer_rate_dps, angle = m->outer_angle_deg;
    if (!finite_all({inner, outer, angle}) || inner < rins_io::kMinInnerRateDps ||
        inner > rins_io::kMaxInnerRateDps || m->inner_cycles < rins_io::kMinInnerCycles ||
        m->inner_cycles > rins_io::kMaxInnerCycles || outer < rins_io::kMinOuterRateDps ||
        outer > rins_io::kMaxOuterRateDps || angle < rins_io::kMinOuterAngleDeg ||
        angle > rins_io::kMaxOuterAngleDeg) {
      return AckResult::kOutOfRange;
    }
    scheme_ = {inner, m->inner_cycles, outer, angle};
    return AckResult::kOk;
  }
  if (std::holds_alternative<rins_io::StartScheme>(message)) {
    if (busy) return AckResult::kBusy;
    gimbals_.start_scheme(scheme_, t);
    return AckResult::kOk;
  }
  if (std::holds_alternative<rins_io::Stop>(message)) {
    gimbals_.stop(t);
    return AckResult::kOk;
  }
  if (const auto* m = std::get_if<rins_io::SetCompensation>(&message)) {
    if (!finite_all({m->encoder_delay_s, m->accel_delay_s}) ||
        std::abs(m->encoder_delay_s) > rins_io::kMaxCompensationS ||
        std::abs(m->accel_delay_s) > rins_io::kMaxCompensationS) {
      return AckResult::kOutOfRange;
    }
    comp_ge_s_ = m->encoder_delay_s;
    comp_ga_s_ = m->accel_delay_s;
    return AckResult::kOk;
  }
  if (const auto* m = std::get_if<rins_io::NavReset>(&message)) {
    if (busy) return AckResult::kBusy;
    const double h = m->height_m;
    if (!finite_all({m->lat_deg, m->lon_deg, h}) || std::abs(m->lat_deg) > 89.0 ||
        m->lon_deg < -180.0 || m->lon_deg > 360.0 || h < -1000.0 || h > 10000.0) {
      return AckResult::kOutOfRange;
    }
    reset_navigation(m->lat_deg * kDegToRad, m->lon_deg * kDegToRad, h);
    return AckResult::kOk;
  }
  return AckResult::kUnknownCommand;
}

// Sensors: the gyro increment over [t0, t1], the accelerometer's dt_ga earlier, with the grade's
// errors (noise drawn gyro first, then accelerometer: the seed's sequence).
World::Increments World::sense_imu(double t0, double t1) {
  const double dga = config_.accel_delay_s;
  Increments inc{motion_.gyro_increment(t0, t1), motion_.accel_increment(t0 - dga, t1 - dga)};
  inc.dtheta = gyro_scale_.cwiseProduct(inc.dtheta) + gyro_bias_rps_ * kCycleS;
  inc.dv = accel_scale_.cwiseProduct(inc.dv) + accel_bias_mps2_ * kCycleS;
  if (gyro_sigma_rad_ > 0) {
    for (int i = 0; i < 3; ++i) inc.dtheta[i] += gyro_sigma_rad_ * noise_rng_.normal();
  }
  if (accel_sigma_mps_ > 0) {
    for (int i = 0; i < 3; ++i) inc.dv[i] += accel_sigma_mps_ * noise_rng_.normal();
  }
  return inc;
}

// Encoders: the true gimbal angles dt_ge (plus any rate-dependent latency) after t.
World::EncoderCounts World::encoders_at(double t, EncoderModel& inner_model,
                                        EncoderModel& outer_model) const {
  const double te = t + config_.encoder_delay_s;
  const auto latency = [t](const EncoderErrors& e, const AxisProfile& axis) {
    return e.delay_per_dps_s != 0 ? e.delay_per_dps_s * std::abs(axis.at(t).rate_dps) : 0.0;
  };
  const ProfileSample inner =
      gimbals_.inner().at(te + latency(config_.inner_encoder, gimbals_.inner()));
  const ProfileSample outer =
      gimbals_.outer().at(te + latency(config_.outer_encoder, gimbals_.outer()));
  return {inner_model.read(inner.angle_deg, inner.rate_dps),
          outer_model.read(outer.angle_deg, outer.rate_dps)};
}

World::EncoderCounts World::read_encoders(double t1) {
  return encoders_at(t1, inner_encoder_, outer_encoder_);
}

// Navigation with the unit's compensation (accelerometer advanced, encoders delayed); returns the
// reported body attitude C_b_n.
Eigen::Matrix3d World::navigate(const Increments& inc, const EncoderCounts& reported, double t1) {
  const Eigen::Vector3d dv_used = inc.dv + (comp_ga_s_ / kCycleS) * (inc.dv - prev_dv_);
  prev_dv_ = inc.dv;
  nav_.update(inc.dtheta, dv_used, kCycleS);
  // Delaying the encoder by dt_comp: the reading of t1 - dt_comp, exact (an interpolation of the
  // 200 Hz readings erred over every acceleration ramp, which the estimators measured as a 2 us
  // residual delay after compensation). Without compensation that is the reported reading.
  EncoderCounts nav_counts = reported;
  if (comp_ge_s_ != 0.0) {
    nav_counts = encoders_at(t1 - comp_ge_s_, nav_inner_encoder_, nav_outer_encoder_);
  } else {
    nav_inner_encoder_ = inner_encoder_;  // the same direction memory, should compensation start
    nav_outer_encoder_ = outer_encoder_;
  }
  nav_inner_trig_.set(EncoderModel::counts_to_deg(nav_counts.inner) * kDegToRad);
  nav_outer_trig_.set(EncoderModel::counts_to_deg(nav_counts.outer) * kDegToRad);
  return nav_.C_u_n() * sim::C_b_u(nav_inner_trig_, nav_outer_trig_);
}

void World::fill_nav_frame(const Eigen::Matrix3d& C_b_n, const EncoderCounts& counts, double t1) {
  rins_io::NavFrame& f = last_nav_;
  f.counter = static_cast<std::uint32_t>(config_.counter_start + cycles_);
  const int step = gimbals_.step(t1);
  f.status = static_cast<std::uint16_t>(rins_io::kStatusNavValid |
                                        (gimbals_.moving(t1) ? rins_io::kStatusGimbalsMoving : 0) |
                                        (step << rins_io::kStatusStepShift));
  f.heading_deg = wrap_360(std::atan2(C_b_n(0, 1), C_b_n(1, 1)) * kRadToDeg);
  f.pitch_deg = std::asin(std::clamp(C_b_n(2, 1), -1.0, 1.0)) * kRadToDeg;
  f.roll_deg = std::atan2(-C_b_n(2, 0), C_b_n(2, 2)) * kRadToDeg;
  f.vel_east_mps = nav_.v_n().x();
  f.vel_north_mps = nav_.v_n().y();
  f.vel_up_mps = nav_.v_n().z();
  f.lat_deg = nav_.lat_rad() * kRadToDeg;
  f.lon_deg = nav_.lon_rad() * kRadToDeg;
  f.height_m = static_cast<float>(nav_.height_m());
  f.inner_counts = counts.inner;
  f.outer_counts = counts.outer;
}

// The cycle's NAV frame, then its IMU frame (raw increments) when enabled; each may be dropped by
// the link (drawn NAV first, then IMU: the link seed's sequence).
void World::send_frames(const Increments& inc) {
  const double drop = config_.link.frame_drop_rate;
  if (drop == 0.0 || link_rng_.uniform() >= drop) {
    const std::size_t start = out_.size();
    rins_io::encode(last_nav_, out_);
    emit(start);
  }
  if (config_.imu_frames && (drop == 0.0 || link_rng_.uniform() >= drop)) {
    const Eigen::Vector3d& dt = inc.dtheta;
    const rins_io::ImuFrame imu{
        last_nav_.counter, {dt.x(), dt.y(), dt.z()}, {inc.dv.x(), inc.dv.y(), inc.dv.z()}};
    const std::size_t start = out_.size();
    rins_io::encode(imu, out_);
    emit(start);
  }
}

void World::run_cycle() {
  const double t0 = static_cast<double>(cycles_) * kCycleS;
  const double t1 = static_cast<double>(cycles_ + 1) * kCycleS;
  const Increments inc = sense_imu(t0, t1);
  if (!have_prev_dv_) {  // the first cycle has no earlier increment
    prev_dv_ = inc.dv;
    have_prev_dv_ = true;
  }
  const EncoderCounts counts = read_encoders(t1);
  fill_nav_frame(navigate(inc, counts, t1), counts, t1);
  send_frames(inc);
  ++cycles_;
  if (cycles_ % kForgetEveryCycles == 0) {
    table_.forget_before(now() - kKeepHistoryS);
    gimbals_.forget_before(now() - kKeepHistoryS);
  }
}

void World::emit(std::size_t frame_start) {
  if (config_.link.bit_error_rate <= 0.0) return;
  const double bits = 8.0 * static_cast<double>(out_.size() - frame_start);
  while (bits_to_next_error_ < bits) {
    const auto bit = static_cast<std::size_t>(bits_to_next_error_);
    out_[frame_start + bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    bits_to_next_error_ += 1.0 + std::floor(std::log(1.0 - link_rng_.uniform()) /
                                            std::log1p(-config_.link.bit_error_rate));
  }
  bits_to_next_error_ -= bits;
}

void World::advance_to(double t_s, rins_io::ByteSink& sink) {
  // Cycle j runs when its end (j+1)T <= t_s (with a little slack for rounding of t_s).
  const double target_cycles = std::floor(t_s / kCycleS + 1e-9);
  while (static_cast<double>(cycles_) < target_cycles) {
    run_cycle();
    if (out_.size() >= kFlushBytes) {
      sink.on_bytes(out_);
      out_.clear();
    }
  }
  if (!out_.empty()) {
    sink.on_bytes(out_);
    out_.clear();
  }
}

}  // namespace hilt::sim
