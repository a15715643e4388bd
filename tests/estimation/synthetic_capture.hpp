#pragma once
// A kinematic generator of NAV frames for the estimation tests and benchmark: the rotation scheme's
// trapezoidal gimbal moves sampled at 200 Hz, and the heading and velocity errors the physics
// predicts (docs/estimation.md): heading error = cos(phi_out) * inner encoder error, with the
// encoder reading the angle at t + dt_ge, hysteresis and a first harmonic; velocity error along x_b
// horizontal = g dt_ga (theta(t) - theta(0)) plus the integral of the accelerometer bias as the
// gimbals turn it; drift, random walks, encoder quantisation, dropped frames, counter wrap.
// It is independent of the estimators (it shares no code with them) but not of the physics: the
// shared samples and the simulator check the physics.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "rins_io/codec.hpp"
#include "rins_io/messages.hpp"
#include "rins_io/nav_sample.hpp"

namespace hilt::estimation::testing {

struct SyntheticOptions {
  std::vector<double> rates_dps{1, 6, 12};
  int cycles = 1;
  bool steps_3_4 = true;  // false: steps 1-2 only
  double outer_rate_dps = 30, outer_angle_deg = 180;
  double inner_accel_dps2 = 50, outer_accel_dps2 = 100;
  double rest_s = 10, gap_s = 5;
  double dt_ge_s = 3.5e-4, dt_ga_s = 5.2e-4;
  double error_after_forward_deg = 0, error_after_backward_deg = 0;  // inner encoder hysteresis
  double harmonic_deg = 0, harmonic_phase_deg = 0;  // reading += A sin(true + phase)
  double heading_deg = 0;                           // body heading of the table
  double heading_drift_dph = 0;                     // deg/h
  double arw_dpsh = 0;                              // deg/sqrt(h)
  double gyro_scale_factor = 0;                     // heading error per inner radian
  double vrw_mps_rts = 0;                           // m/s/sqrt(s)
  double accel_bias_mps2[3] = {0, 0, 0};            // IMU x, y, z
  double schuler_amplitude_mps = 0;                 // slow oscillation of the velocity error
  double gravity_mps2 = 9.801542568502226;
  double lat_deg = 40, height_m = 50;
  bool quantise = true;
  double drop_rate = 0;
  std::uint32_t counter_start = 0;
  std::uint64_t seed = 1;
};

class SyntheticCapture {
 public:
  explicit SyntheticCapture(const SyntheticOptions& o) : o_(o) { build_timeline(); }

  double duration_s() const { return end_s_; }

  // Calls `sink` for every NAV frame that is not dropped, in order.
  void generate(const std::function<void(const rins_io::NavFrame&)>& sink) const {
    std::mt19937_64 rng(o_.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const double T = 1.0 / rins_io::kNavRateHz;
    const double rw_step = o_.arw_dpsh / 60.0 * std::sqrt(T);
    const double vrw_step = o_.vrw_mps_rts * std::sqrt(T);
    const std::int64_t n = static_cast<std::int64_t>(end_s_ / T);
    double heading_walk = 0, vel_walk_u = 0, vel_walk_v = 0, bias_vel = 0;
    int last_dir = 1;
    const double rad = std::numbers::pi / 180;
    const double theta0 = 0;
    State prev = state_at(0);
    for (std::int64_t k = 0; k <= n; ++k) {
      const double t = k * T;
      const State s = state_at(t);
      // Hysteresis state follows the true direction of motion.
      if (s.inner_rate > 1e-9) last_dir = 1;
      if (s.inner_rate < -1e-9) last_dir = -1;
      const State lead = state_at(t + o_.dt_ge_s);
      double reading = lead.inner_deg +
                       (last_dir > 0 ? o_.error_after_forward_deg : o_.error_after_backward_deg) +
                       o_.harmonic_deg * std::sin((lead.inner_deg + o_.harmonic_phase_deg) * rad);
      std::uint32_t inner_counts = to_counts(reading);
      std::uint32_t outer_counts = to_counts(state_at(t).outer_deg);
      const double inner_read_deg =
          o_.quantise ? counts_to_unwrapped(inner_counts, reading) : reading;
      const double cos_out = std::cos(s.outer_deg * rad);
      heading_walk += rw_step * normal(rng);
      const double heading = o_.heading_deg + cos_out * (inner_read_deg - s.inner_deg) +
                             o_.heading_drift_dph / 3600.0 * t + heading_walk +
                             cos_out * o_.gyro_scale_factor * s.inner_deg * rad;
      // Velocity along x_b horizontal (u) and along y_b horizontal (v).
      if (k > 0) {
        const double dt = T;
        const double th = 0.5 * (s.outer_deg + prev.outer_deg) * rad;
        const double ph = 0.5 * (s.inner_deg + prev.inner_deg) * rad;
        const double* b = o_.accel_bias_mps2;
        const double bx = b[0] * std::cos(ph) - b[1] * std::sin(ph);
        bias_vel += (std::cos(th) * bx + std::sin(th) * b[2]) * dt;
        vel_walk_u += vrw_step * normal(rng);
        vel_walk_v += vrw_step * normal(rng);
      }
      const double delay_vel = o_.gravity_mps2 * o_.dt_ga_s * (s.outer_deg * rad - theta0);
      const double v_u = delay_vel + bias_vel + vel_walk_u +
                         o_.schuler_amplitude_mps * std::sin(2 * std::numbers::pi * t / 5066.0);
      const double v_v = vel_walk_v;
      const double psi = o_.heading_deg * rad;
      // u = (cos psi, -sin psi), v = (sin psi, cos psi) in (east, north).
      rins_io::NavFrame f;
      f.counter = o_.counter_start + static_cast<std::uint32_t>(k);
      f.status = rins_io::kStatusNavValid | (s.moving ? rins_io::kStatusGimbalsMoving : 0);
      f.heading_deg = std::fmod(heading + 720.0, 360.0);
      f.vel_east_mps = v_u * std::cos(psi) + v_v * std::sin(psi);
      f.vel_north_mps = -v_u * std::sin(psi) + v_v * std::cos(psi);
      f.lat_deg = o_.lat_deg;
      f.lon_deg = 116;
      f.height_m = static_cast<float>(o_.height_m);
      f.inner_counts = inner_counts;
      f.outer_counts = outer_counts;
      prev = s;
      if (o_.drop_rate > 0 && uniform(rng) < o_.drop_rate) continue;
      sink(f);
    }
  }

  std::vector<rins_io::NavFrame> frames() const {
    std::vector<rins_io::NavFrame> out;
    generate([&](const rins_io::NavFrame& f) { out.push_back(f); });
    return out;
  }

 private:
  struct Move {
    int axis;  // 0 inner, 1 outer
    double t0, angle, rate, accel, start_deg;
    double t_acc, t_cruise, duration, peak;
  };
  struct State {
    double inner_deg = 0, outer_deg = 0, inner_rate = 0;
    bool moving = false;
  };

  void add_move(int axis, double angle) {
    Move m;
    m.axis = axis;
    m.t0 = now_;
    m.angle = angle;
    m.rate = axis == 0 ? current_rate_ : o_.outer_rate_dps;
    m.accel = axis == 0 ? o_.inner_accel_dps2 : o_.outer_accel_dps2;
    m.start_deg = axis == 0 ? inner_pos_ : outer_pos_;
    const double a = std::abs(angle);
    m.peak = std::min(m.rate, std::sqrt(a * m.accel));
    m.t_acc = m.peak / m.accel;
    m.t_cruise = (a - m.peak * m.t_acc) / m.peak;
    m.duration = 2 * m.t_acc + m.t_cruise;
    moves_.push_back(m);
    now_ += m.duration;
    (axis == 0 ? inner_pos_ : outer_pos_) += angle;
  }

  void build_timeline() {
    now_ = o_.rest_s;
    for (std::size_t r = 0; r < o_.rates_dps.size(); ++r) {
      current_rate_ = o_.rates_dps[r];
      for (int c = 0; c < o_.cycles; ++c) {
        add_move(0, 360);
        add_move(0, -360);
      }
      add_move(1, o_.outer_angle_deg);
      if (o_.steps_3_4) {
        for (int c = 0; c < o_.cycles; ++c) {
          add_move(0, 360);
          add_move(0, -360);
        }
        add_move(1, -o_.outer_angle_deg);
      }
      now_ += r + 1 < o_.rates_dps.size() ? o_.gap_s : o_.rest_s;
    }
    end_s_ = now_;
  }

  static double travelled(const Move& m, double tau, double* rate) {
    const double s = m.angle >= 0 ? 1.0 : -1.0;
    if (tau <= 0) {
      *rate = 0;
      return 0;
    }
    if (tau >= m.duration) {
      *rate = 0;
      return m.angle;
    }
    double d;
    if (tau < m.t_acc) {
      d = 0.5 * m.accel * tau * tau;
      *rate = m.accel * tau;
    } else if (tau < m.t_acc + m.t_cruise) {
      d = 0.5 * m.peak * m.t_acc + m.peak * (tau - m.t_acc);
      *rate = m.peak;
    } else {
      const double u = m.duration - tau;
      d = std::abs(m.angle) - 0.5 * m.accel * u * u;
      *rate = m.accel * u;
    }
    *rate *= s;
    return s * d;
  }

  State state_at(double t) const {
    State st;
    st.inner_deg = 0;
    st.outer_deg = 0;
    // Moves are in time order; find the last move of each axis that started before t.
    auto it = std::upper_bound(moves_.begin(), moves_.end(), t,
                               [](double v, const Move& m) { return v < m.t0; });
    bool found_inner = false, found_outer = false;
    while (it != moves_.begin() && !(found_inner && found_outer)) {
      --it;
      double rate = 0;
      if (it->axis == 0 && !found_inner) {
        st.inner_deg = it->start_deg + travelled(*it, t - it->t0, &rate);
        st.inner_rate = rate;
        st.moving = st.moving || (t > it->t0 && t < it->t0 + it->duration);
        found_inner = true;
      } else if (it->axis == 1 && !found_outer) {
        st.outer_deg = it->start_deg + travelled(*it, t - it->t0, &rate);
        st.moving = st.moving || (t > it->t0 && t < it->t0 + it->duration);
        found_outer = true;
      }
    }
    return st;
  }

  std::uint32_t to_counts(double deg) const {
    const double c = deg / 360.0 * rins_io::kEncoderCountsPerRev;
    const double wrapped =
        std::fmod(std::round(c), static_cast<double>(rins_io::kEncoderCountsPerRev));
    return static_cast<std::uint32_t>(wrapped < 0 ? wrapped + rins_io::kEncoderCountsPerRev
                                                  : wrapped);
  }
  // The quantised reading as an angle near `deg` (undoing the wrap to [0, 2^26)).
  static double counts_to_unwrapped(std::uint32_t counts, double deg) {
    const double lsb = 360.0 / rins_io::kEncoderCountsPerRev;
    const double base = std::floor(deg / 360.0) * 360.0;
    double v = base + counts * lsb;
    if (v - deg > 180) v -= 360;
    if (deg - v > 180) v += 360;
    return v;
  }

  SyntheticOptions o_;
  std::vector<Move> moves_;
  double now_ = 0, end_s_ = 0, current_rate_ = 0, inner_pos_ = 0, outer_pos_ = 0;
};

// NavSamples as the capture reader would deliver them (counter unwrapped).
inline std::vector<rins_io::NavSample> to_samples(const std::vector<rins_io::NavFrame>& frames) {
  std::vector<rins_io::NavSample> out;
  out.reserve(frames.size());
  rins_io::CounterUnwrapper unwrapper;
  for (const rins_io::NavFrame& f : frames)
    out.push_back(rins_io::to_sample(f, unwrapper.unwrap(f.counter)));
  return out;
}

// Writes the frames as a capture file; flips each bit with probability `bit_error_rate`.
inline void write_capture(const SyntheticCapture& capture, const std::filesystem::path& path,
                          double bit_error_rate = 0, std::uint64_t seed = 7) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + path.string());
  std::mt19937_64 rng(seed);
  std::geometric_distribution<std::uint64_t> gap(bit_error_rate > 0 ? bit_error_rate : 0.5);
  std::uint64_t next_flip = bit_error_rate > 0 ? gap(rng) : ~0ull, bit = 0;
  std::vector<std::uint8_t> bytes;
  capture.generate([&](const rins_io::NavFrame& frame) {
    bytes.clear();
    rins_io::encode(frame, bytes);
    for (std::uint8_t& byte : bytes) {
      while (next_flip < bit + 8) {
        byte ^= static_cast<std::uint8_t>(1u << (next_flip - bit));
        next_flip += 1 + gap(rng);
      }
      bit += 8;
    }
    std::fwrite(bytes.data(), 1, bytes.size(), f);
  });
  std::fclose(f);
}

}  // namespace hilt::estimation::testing
