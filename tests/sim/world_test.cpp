// Physics of the simulated rig: the stairs come out of the sensors' timing and the strapdown
// computation, with the sizes and signs of ICD RINS-SER-1 and the paper.
#include "sim/world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <complex>

#include "core/error.hpp"
#include "rins_io/codec.hpp"
#include "sim/site.hpp"
#include "sim_test_util.hpp"

namespace hilt::sim {
namespace {

using test::heading_180;
using test::mean_over;
using test::ParsingSink;
using test::vel_east;

constexpr double kStairRelTol = 0.02;     // 2 % (docs/simulator.md)
constexpr double kResidualRelTol = 0.02;  // compensated stair vs uncompensated
constexpr double kRestAttitudeTolDeg = 1e-6;
constexpr double kRestVelocityTolMps = 1e-6;
constexpr double kSchulerPeriodS = 84.4 * 60.0;
constexpr double kSchulerRelTol = 0.01;
constexpr double kCruiseMarginS = 0.5;  // after the ramps, before the next

WorldConfig ideal_config(double dt_ge, double dt_ga) {
  WorldConfig c;
  c.make_ideal();
  c.encoder_delay_s = dt_ge;
  c.accel_delay_s = dt_ga;
  return c;
}

struct SchemeTimes {
  double start, end;
};

SchemeTimes start_scheme(World& w, rins_io::ByteSink& sink, double inner_rate, int cycles,
                         double rest_s = 10.0) {
  w.advance_to(w.now() + rest_s, sink);
  EXPECT_EQ(w.command(rins_io::SetScheme{static_cast<float>(inner_rate),
                                         static_cast<std::uint16_t>(cycles), 30.0f, 180.0f}),
            rins_io::AckResult::kOk);
  const double start = w.now();
  EXPECT_EQ(w.command(rins_io::StartScheme{}), rins_io::AckResult::kOk);
  return {start, w.gimbals().scheme_end_s()};
}

// Heading in the backward minus the forward pass of the first inner cycle of step 1.
double step1_stair_deg(double rate_dps, double dt_ge, double comp_ge = 0.0,
                       double hysteresis_deg = 0.0) {
  WorldConfig c = ideal_config(dt_ge, 0.0);
  c.inner_encoder.hysteresis_deg = hysteresis_deg;
  World w(c);
  ParsingSink sink;
  if (comp_ge != 0.0) {
    EXPECT_EQ(w.command(rins_io::SetCompensation{comp_ge, 0.0}), rins_io::AckResult::kOk);
  }
  const SchemeTimes s = start_scheme(w, sink, rate_dps, 1);
  const double accel_time = rate_dps / GimbalModel::kInnerAccelDps2;
  const double pass = 360.0 / rate_dps + accel_time;
  w.advance_to(s.start + 2 * pass + 1.0, sink);
  const auto& f = sink.frames.nav;
  const double fwd = mean_over(f, s.start + accel_time + kCruiseMarginS,
                               s.start + pass - accel_time - kCruiseMarginS, heading_180);
  const double bwd = mean_over(f, s.start + pass + accel_time + kCruiseMarginS,
                               s.start + 2 * pass - accel_time - kCruiseMarginS, heading_180);
  return bwd - fwd;
}

class HeadingStair : public ::testing::TestWithParam<double> {};

TEST_P(HeadingStair, IsTwiceRateTimesDelayAndChangesSignWithTheDelay) {
  const double rate = GetParam();
  constexpr double kDtGe = 3.5e-4;
  const double expected = 2.0 * rate * kDtGe;  // 7.0e-4, 4.2e-3, 8.4e-3 deg
  const double stair = step1_stair_deg(rate, kDtGe);
  // phi_out = 0: the heading is lower in backward rotation when the encoder leads.
  EXPECT_LT(stair, 0.0);
  EXPECT_NEAR(std::abs(stair), expected, kStairRelTol * expected)
      << "rate " << rate << " stair " << stair;
  const double reversed = step1_stair_deg(rate, -kDtGe);
  EXPECT_GT(reversed, 0.0);
  EXPECT_NEAR(reversed, expected, kStairRelTol * expected);
  std::printf(
      "[ figure ] rate %5.1f deg/s: stair %+.5e deg (expected %.5e, %+.3f %%), "
      "dt_ge<0: %+.5e\n",
      rate, stair, expected, 100.0 * (std::abs(stair) / expected - 1.0), reversed);
}

INSTANTIATE_TEST_SUITE_P(Rates, HeadingStair, ::testing::Values(1.0, 6.0, 12.0));

TEST(HeadingStair, SetCompensationRemovesIt) {
  constexpr double kDtGe = 3.5e-4;
  for (double rate : {1.0, 12.0}) {
    const double raw = step1_stair_deg(rate, kDtGe);
    const double compensated = step1_stair_deg(rate, kDtGe, kDtGe);
    EXPECT_LT(std::abs(compensated), kResidualRelTol * std::abs(raw))
        << "rate " << rate << ": " << compensated << " vs " << raw;
    std::printf("[ figure ] rate %4.1f: compensated stair %+.3e deg (%.3f %% of %+.3e)\n", rate,
                compensated, 100.0 * std::abs(compensated / raw), raw);
  }
}

TEST(HeadingStair, HysteresisAddsAConstantToTheStair) {
  // stair (forward minus backward heading at phi_out = 0) = 2 w dt_ge + h.
  constexpr double kDtGe = 2e-4, kH = 2e-4;
  for (double rate : {6.0, 12.0}) {
    const double stair = -step1_stair_deg(rate, kDtGe, 0.0, kH);
    const double expected = 2.0 * rate * kDtGe + kH;
    EXPECT_NEAR(stair, expected, kStairRelTol * expected) << rate;
  }
  EXPECT_NEAR(-step1_stair_deg(6.0, 0.0, 0.0, kH), kH, kStairRelTol * kH);
}

TEST(HeadingStair, EncoderHarmonicIsPeriodicInTheInnerAngle) {
  constexpr double kAmp = 0.005, kPhase = 40.0, kRate = 30.0;
  WorldConfig c = ideal_config(0.0, 0.0);
  c.inner_encoder.harmonic_amp_deg = kAmp;
  c.inner_encoder.harmonic_phase_deg = kPhase;
  World w(c);
  ParsingSink sink;
  const SchemeTimes s = start_scheme(w, sink, kRate, 1);
  w.advance_to(s.start + 12.0, sink);
  double max_err = 0;
  for (const rins_io::NavFrame& f : sink.frames.nav) {
    if (test::state_time_s(f) < s.start) continue;
    const double phi = EncoderModel::counts_to_deg(f.inner_counts);
    // The reading is true + A sin(true + phase); the reported heading carries it (cos 0 = 1).
    const double expected = kAmp * std::sin((phi + kPhase) * kDegToRad);
    max_err = std::max(max_err, std::abs(wrap_180(f.heading_deg) - expected));
  }
  EXPECT_LT(max_err, 2e-5);  // A sin evaluated at the reading instead of the true angle, counts
}

TEST(HeadingStair, ReversesWithTheOuterAngleInStep3) {
  constexpr double kDtGe = 3.5e-4, kRate = 60.0;
  World w(ideal_config(kDtGe, 0.0));
  ParsingSink sink;
  const SchemeTimes s = start_scheme(w, sink, kRate, 1);
  w.advance_to(s.end + 1.0, sink);
  const double ramp = kRate / GimbalModel::kInnerAccelDps2, pass = 360.0 / kRate + ramp;
  const double outer_move = 180.0 / 30.0 + 30.0 / GimbalModel::kOuterAccelDps2;
  const double t3 = s.start + 2 * pass + outer_move;  // step 3 starts
  const auto& f = sink.frames.nav;
  const double fwd =
      mean_over(f, t3 + ramp + kCruiseMarginS, t3 + pass - ramp - kCruiseMarginS, heading_180);
  const double bwd = mean_over(f, t3 + pass + ramp + kCruiseMarginS,
                               t3 + 2 * pass - ramp - kCruiseMarginS, heading_180);
  const double expected = 2.0 * kRate * kDtGe;
  EXPECT_NEAR(bwd - fwd, +expected, kStairRelTol * expected);  // cos(180 deg) = -1
}

// East velocity after minus before the flips of steps 2 and 4.
struct FlipSteps {
  double step2, step4;
};
FlipSteps flip_steps(double dt_ga, double comp_ga = 0.0) {
  World w(ideal_config(0.0, dt_ga));
  ParsingSink sink;
  if (comp_ga != 0.0) {
    EXPECT_EQ(w.command(rins_io::SetCompensation{0.0, comp_ga}), rins_io::AckResult::kOk);
  }
  constexpr double kRate = 60.0;
  const SchemeTimes s = start_scheme(w, sink, kRate, 1);
  w.advance_to(s.end + 2.0, sink);
  const double pass = 360.0 / kRate + kRate / GimbalModel::kInnerAccelDps2;
  const double outer_move = 180.0 / 30.0 + 30.0 / GimbalModel::kOuterAccelDps2;
  const double f2 = s.start + 2 * pass, f4 = s.end - outer_move;
  constexpr double kWindowS = 1.0;
  const auto& f = sink.frames.nav;
  auto step = [&](double t0, double t1) {
    return mean_over(f, t1, t1 + kWindowS, vel_east) - mean_over(f, t0 - kWindowS, t0, vel_east);
  };
  return {step(f2, f2 + outer_move), step(f4, f4 + outer_move)};
}

TEST(VelocityStair, IsGravityTimesPiTimesDelayOppositeForTheTwoFlips) {
  constexpr double kDtGa = 5.2e-4;
  const double g = normal_gravity_mps2(40.0 * kDegToRad, 50.0);
  const double expected = g * kPi * kDtGa;  // about 0.016 m/s
  const FlipSteps s = flip_steps(kDtGa);
  // +180 deg about north (step 2) with a lagging accelerometer: east velocity steps up.
  EXPECT_NEAR(s.step2, +expected, kStairRelTol * expected);
  EXPECT_NEAR(s.step4, -expected, kStairRelTol * expected);
  const FlipSteps r = flip_steps(-kDtGa);
  EXPECT_NEAR(r.step2, -expected, kStairRelTol * expected);
  EXPECT_NEAR(r.step4, +expected, kStairRelTol * expected);
  std::printf(
      "[ figure ] flip stairs %+.6f / %+.6f m/s (expected %.6f: %+.3f %%, %+.3f %%); "
      "dt_ga<0: %+.6f / %+.6f\n",
      s.step2, s.step4, expected, 100 * (s.step2 / expected - 1), 100 * (-s.step4 / expected - 1),
      r.step2, r.step4);
}

TEST(VelocityStair, SetCompensationRemovesIt) {
  constexpr double kDtGa = 5.2e-4;
  const FlipSteps raw = flip_steps(kDtGa);
  const FlipSteps comp = flip_steps(kDtGa, kDtGa);
  EXPECT_LT(std::abs(comp.step2), kResidualRelTol * std::abs(raw.step2));
  EXPECT_LT(std::abs(comp.step4), kResidualRelTol * std::abs(raw.step4));
  std::printf("[ figure ] compensated flip stairs %+.2e / %+.2e m/s (%.3f %%, %.3f %%)\n",
              comp.step2, comp.step4, 100 * std::abs(comp.step2 / raw.step2),
              100 * std::abs(comp.step4 / raw.step4));
}

TEST(Rest, IdealSensorsStayAtTruthForAnHour) {
  WorldConfig c;
  c.make_ideal();
  c.site.table_zero_azimuth_deg = 30.0;  // heading 30: the rest is not a special case of identity
  World w(c);
  rins_io::NullSink sink;
  double max_att = 0, max_vel = 0;
  for (int minute = 1; minute <= 60; ++minute) {
    w.advance_to(minute * 60.0, sink);
    const rins_io::NavFrame& f = w.last_nav_frame();
    max_att = std::max({max_att, std::abs(wrap_180(f.heading_deg - 30.0)), std::abs(f.pitch_deg),
                        std::abs(f.roll_deg)});
    max_vel = std::max({max_vel, std::abs(f.vel_east_mps), std::abs(f.vel_north_mps)});
  }
  EXPECT_LT(max_att, kRestAttitudeTolDeg);
  EXPECT_LT(max_vel, kRestVelocityTolMps);
  EXPECT_NEAR(w.last_nav_frame().lat_deg, 40.0, 1e-9);
  std::printf("[ figure ] 1 h at rest, ideal: max attitude error %.2e deg, velocity %.2e m/s\n",
              max_att, max_vel);
}

// Schuler frequency from the horizontal velocity error: w = v_E + i v_N is fitted with
// c0 + c1 u + c2 u^2 + A exp(i (ws - wf) t) + B exp(-i (ws + wf) t) (u = t / 1000 s), the two
// Schuler modes turned by the Foucault rate wf = W sin(lat) (clockwise in the north), the
// polynomial for the slow terms of the gyro biases; ws by a scan refined by golden section.
double fit_schuler_frequency(const std::vector<double>& t, const std::vector<double>& v_east,
                             const std::vector<double>& v_north, double w_foucault, double w_lo,
                             double w_hi) {
  using C = std::complex<double>;
  using Vector5c = Eigen::Matrix<C, 5, 1>;
  auto residual = [&](double ws) {
    auto row_at = [&](double ti) {
      const double u = ti / 1000.0;
      Vector5c row;
      row << 1.0, u, u * u, std::polar(1.0, (ws - w_foucault) * ti),
          std::polar(1.0, -(ws + w_foucault) * ti);
      return row;
    };
    Eigen::Matrix<C, 5, 5> A = Eigen::Matrix<C, 5, 5>::Zero();
    Vector5c y = Vector5c::Zero();
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Vector5c row = row_at(t[i]);
      A += row.conjugate() * row.transpose();
      y += row.conjugate() * C(v_east[i], v_north[i]);
    }
    const Vector5c x = A.fullPivLu().solve(y);
    double sum = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      sum += std::norm(C(v_east[i], v_north[i]) - (row_at(t[i]).transpose() * x).value());
    }
    return sum;
  };
  double best = w_lo, best_r = residual(w_lo);
  const int kScan = 100;
  for (int i = 1; i <= kScan; ++i) {
    const double w = w_lo + (w_hi - w_lo) * i / kScan;
    const double r = residual(w);
    if (r < best_r) best = w, best_r = r;
  }
  double a = best - (w_hi - w_lo) / kScan, b = best + (w_hi - w_lo) / kScan;
  constexpr double kGolden = 0.6180339887498949;
  for (int i = 0; i < 50; ++i) {
    const double c = b - kGolden * (b - a), d = a + kGolden * (b - a);
    if (residual(c) < residual(d)) {
      b = d;
    } else {
      a = c;
    }
  }
  return 0.5 * (a + b);
}

TEST(Rest, DefaultBiasesGiveTheSchulerPeriod) {
  WorldConfig c;  // default biases (signs drawn from the seed)
  c.seed = 7;
  // Random walks off: angle random walk alone drives a Schuler response of about 0.1 m/s over
  // two periods, as large as the biases', whose random phase would blur the fitted period.
  c.imu.gyro_arw_dpsh = 0.0;
  c.imu.accel_vrw_ug_rhz = 0.0;
  World w(c);
  rins_io::NullSink sink;
  std::vector<double> t, v_north, v_east;
  const double duration = 2.0 * kSchulerPeriodS;
  for (double s = 10.0; s <= duration; s += 10.0) {
    w.advance_to(s, sink);
    t.push_back(w.now());
    v_north.push_back(w.last_nav_frame().vel_north_mps);
    v_east.push_back(w.last_nav_frame().vel_east_mps);
  }
  const double w_nominal = 2 * kPi / kSchulerPeriodS;
  const double w_foucault = kEarthRateRps * std::sin(40.0 * kDegToRad);
  const double period =
      2 * kPi /
      fit_schuler_frequency(t, v_east, v_north, w_foucault, 0.7 * w_nominal, 1.3 * w_nominal);
  const auto [lo, hi] = std::minmax_element(v_north.begin(), v_north.end());
  EXPECT_NEAR(period, kSchulerPeriodS, kSchulerRelTol * kSchulerPeriodS);
  EXPECT_GT(*hi - *lo, 0.1);  // a real oscillation (20 ug: amplitude ~ b / w_s ~ 0.16 m/s)
  std::printf(
      "[ figure ] Schuler period %.1f s = %.2f min (expected 84.4 min), v_N "
      "peak-to-peak %.3f m/s\n",
      period, period / 60.0, *hi - *lo);
}

TEST(Determinism, SameSeedSameBytesOtherSeedOtherBytes) {
  auto run = [](std::uint64_t seed) {
    WorldConfig c;
    c.seed = seed;
    c.encoder_delay_s = 2e-4;
    c.accel_delay_s = 3e-4;
    c.imu_frames = true;
    World w(c);
    rins_io::VectorSink sink;
    w.advance_to(1.0, sink);
    w.command(rins_io::SetScheme{60.0f, 1, 60.0f, 90.0f});
    w.command(rins_io::StartScheme{});
    w.advance_to(30.0, sink);
    return sink.bytes();
  };
  const auto a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_EQ(a.size(), c.size());
}

TEST(Commands, AcksFollowTheIcd) {
  World w(WorldConfig{});
  ParsingSink sink;
  using rins_io::AckResult;
  EXPECT_EQ(w.command(rins_io::SetScheme{0.05f, 4, 30.0f, 180.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetScheme{6.0f, 0, 30.0f, 180.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetScheme{6.0f, 4, 61.0f, 180.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetScheme{6.0f, 4, 30.0f, 361.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetScheme{NAN, 4, 30.0f, 180.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetCompensation{0.011, 0.0}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::NavReset{95.0, 0.0, 0.0f}), AckResult::kOutOfRange);
  EXPECT_EQ(w.command(rins_io::SetScheme{60.0f, 1, 60.0f, 90.0f}), AckResult::kOk);
  EXPECT_EQ(w.command(rins_io::StartScheme{}), AckResult::kOk);
  w.advance_to(1.0, sink);
  EXPECT_EQ(w.command(rins_io::StartScheme{}), AckResult::kBusy);
  EXPECT_EQ(w.command(rins_io::SetScheme{6.0f, 4, 30.0f, 180.0f}), AckResult::kBusy);
  EXPECT_EQ(w.command(rins_io::NavReset{40.0, 116.0, 50.0f}), AckResult::kBusy);
  EXPECT_EQ(w.command(rins_io::SetCompensation{1e-4, 2e-4}), AckResult::kOk);  // any time
  EXPECT_EQ(w.command(rins_io::Stop{}), AckResult::kOk);
  // Bad length and unknown id through raw frames.
  std::vector<std::uint8_t> bytes;
  const std::uint8_t short_payload[3] = {1, 2, 3};
  rins_io::append_frame(0x13, short_payload, bytes);
  rins_io::append_frame(0x42, {}, bytes);
  w.receive(bytes);
  w.advance_to(2.0, sink);
  const auto& acks = sink.frames.acks;
  ASSERT_EQ(acks.size(), 16u);
  EXPECT_EQ(acks[14].command_id, 0x13);
  EXPECT_EQ(acks[14].result, AckResult::kBadLength);
  EXPECT_EQ(acks[15].command_id, 0x42);
  EXPECT_EQ(acks[15].result, AckResult::kUnknownCommand);
  // ACKs come in the stream before the next NAV frames and after the earlier ones.
  EXPECT_EQ(w.compensation_s()[0], 1e-4);
}

TEST(Commands, StopReturnsToEncoderZeroAndStatusBitsFollow) {
  World w(WorldConfig{});
  ParsingSink sink;
  w.command(rins_io::SetScheme{30.0f, 2, 30.0f, 180.0f});
  w.command(rins_io::StartScheme{});
  w.advance_to(5.0, sink);
  const rins_io::NavFrame moving = w.last_nav_frame();
  EXPECT_TRUE(moving.status & rins_io::kStatusGimbalsMoving);
  EXPECT_EQ(moving.scheme_step(), 1);
  EXPECT_TRUE(moving.status & rins_io::kStatusNavValid);
  EXPECT_NE(moving.inner_counts, 0u);
  w.command(rins_io::Stop{});
  w.advance_to(30.0, sink);
  const rins_io::NavFrame stopped = w.last_nav_frame();
  EXPECT_EQ(stopped.scheme_step(), 0);
  EXPECT_FALSE(stopped.status & rins_io::kStatusGimbalsMoving);
  EXPECT_EQ(stopped.inner_counts, 0u);
  EXPECT_EQ(stopped.outer_counts, 0u);
  EXPECT_EQ(w.command(rins_io::StartScheme{}), rins_io::AckResult::kOk);  // no longer busy
}

TEST(Commands, StepsFollowTheSchemeAndCountersAreConsecutive) {
  WorldConfig c;
  c.counter_start = 0xFFFFFFF0u;  // wraps through 2^32
  World w(c);
  ParsingSink sink;
  w.command(rins_io::SetScheme{60.0f, 1, 60.0f, 90.0f});
  w.command(rins_io::StartScheme{});
  const double end = w.gimbals().scheme_end_s();
  w.advance_to(end + 1.0, sink);
  const auto& f = sink.frames.nav;
  int transitions = 0, last = f.front().scheme_step();
  for (std::size_t i = 1; i < f.size(); ++i) {
    EXPECT_EQ(f[i].counter, f[i - 1].counter + 1u);
    if (f[i].scheme_step() != last) {
      EXPECT_EQ(f[i].scheme_step(), last == 4 ? 0 : last + 1);
      last = f[i].scheme_step();
      ++transitions;
    }
  }
  EXPECT_EQ(transitions, 4);  // 1 -> 2 -> 3 -> 4 -> 0
  EXPECT_EQ(sink.stats().counter_gaps, 0u);
  // 2 x (2 x 7.2 s) inner + 2 x (1.5 + 0.6 s) outer.
  EXPECT_NEAR(end, 2 * 14.4 + 2 * 2.1, 1e-9);
}

TEST(Commands, NavResetRestartsAtRestAtTheGivenPosition) {
  WorldConfig c;
  World w(c);
  rins_io::NullSink sink;
  w.advance_to(600.0, sink);  // biases have built up some velocity
  EXPECT_GT(std::abs(w.last_nav_frame().vel_north_mps) + std::abs(w.last_nav_frame().vel_east_mps),
            1e-3);
  EXPECT_EQ(w.command(rins_io::NavReset{30.0, 100.0, 10.0f}), rins_io::AckResult::kOk);
  w.advance_to(600.005, sink);
  EXPECT_NEAR(w.last_nav_frame().lat_deg, 30.0, 1e-6);
  EXPECT_NEAR(w.last_nav_frame().lon_deg, 100.0, 1e-6);
  EXPECT_FLOAT_EQ(w.last_nav_frame().height_m, 10.0f);
  EXPECT_LT(std::abs(w.last_nav_frame().vel_north_mps), 1e-5);
}

TEST(Imu, FramesCarryTheIncrementsOfEarthRateAndGravityAtRest) {
  WorldConfig c;
  c.make_ideal();
  c.imu_frames = true;
  World w(c);
  ParsingSink sink;
  w.advance_to(1.0, sink);
  ASSERT_EQ(sink.frames.imu.size(), 200u);
  ASSERT_EQ(sink.frames.nav.size(), 200u);
  const rins_io::ImuFrame& f = sink.frames.imu.back();
  EXPECT_EQ(f.counter, sink.frames.nav.back().counter);
  const double T = World::kCycleS;
  const double lat = 40.0 * kDegToRad;
  // u = b = n at rest with zero encoders: dtheta = w_ie_n T, dv = (0, 0, g) T.
  EXPECT_NEAR(f.dtheta_rad[0], 0.0, 1e-18);
  EXPECT_NEAR(f.dtheta_rad[1], kEarthRateRps * std::cos(lat) * T, 1e-18);
  EXPECT_NEAR(f.dtheta_rad[2], kEarthRateRps * std::sin(lat) * T, 1e-18);
  EXPECT_NEAR(f.dv_mps[2], normal_gravity_mps2(lat, 50.0) * T, 1e-15);
}

TEST(Imu, DefaultNoiseHasTheGradesSpread) {
  WorldConfig c;
  c.imu.gyro_bias_dph = {0, 0, 0};
  c.imu.accel_bias_ug = {0, 0, 0};
  c.imu_frames = true;
  World w(c);
  ParsingSink sink;
  w.advance_to(100.0, sink);
  const auto& imu = sink.frames.imu;
  double s_gyro = 0, s_accel = 0;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    s_gyro += std::pow(imu[i].dtheta_rad[0], 2);
    s_accel += std::pow(imu[i].dv_mps[0], 2);
  }
  const double n = static_cast<double>(imu.size());
  const double gyro_sigma = 0.0005 * kDegToRad / 60.0 * std::sqrt(World::kCycleS);
  const double accel_sigma = 5e-6 * kStandardGravity * std::sqrt(World::kCycleS);
  EXPECT_NEAR(std::sqrt(s_gyro / n), gyro_sigma, 0.03 * gyro_sigma);
  EXPECT_NEAR(std::sqrt(s_accel / n), accel_sigma, 0.03 * accel_sigma);
}

TEST(Link, BitErrorsAndDropsReachTheParser) {
  WorldConfig c;
  c.link.bit_error_rate = 1e-5;
  c.link.frame_drop_rate = 0.01;
  World w(c);
  ParsingSink sink;
  w.advance_to(100.0, sink);  // 20000 frames, 14.4 Mbit
  const rins_io::LinkStats& s = sink.stats();
  EXPECT_GT(s.crc_errors, 50u);  // ~ 20000 * 720 bits * 1e-5 = 144 frames hit
  EXPECT_LT(s.crc_errors, 300u);
  EXPECT_NEAR(static_cast<double>(s.nav + s.crc_errors), 0.99 * 20000, 200.0);
  EXPECT_GT(s.counter_gaps, 100u);
}

TEST(Config, ValidateNamesTheBadField) {
  WorldConfig c;
  c.accel_delay_s = 0.02;
  try {
    World w(c);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("accel_delay_s"), std::string::npos) << e.what();
  }
  c = WorldConfig{};
  c.imu.gyro_arw_dpsh = -1;
  EXPECT_THROW(c.validate(), InputError);
  c = WorldConfig{};
  c.site.lat_deg = NAN;
  EXPECT_THROW(c.validate(), InputError);
  c = WorldConfig{};
  c.inner_encoder.hysteresis_deg = 2.0;
  EXPECT_THROW(c.validate(), InputError);
}

TEST(Turntable, ReportedAttitudeFollowsTheTable) {
  WorldConfig c;
  c.make_ideal();
  World w(c);
  rins_io::NullSink sink;
  w.advance_to(1.0, sink);
  w.turntable().move_to(TurntableModel::kOuter, 90.0, 30.0, 100.0, w.now());
  w.advance_to(10.0, sink);
  EXPECT_NEAR(w.last_nav_frame().heading_deg, 90.0, 1e-6);
  w.turntable().move_to(TurntableModel::kMiddle, 10.0, 30.0, 100.0, w.now());
  w.turntable().move_to(TurntableModel::kInner, 350.0, 30.0, 100.0, w.now());
  w.advance_to(20.0, sink);
  EXPECT_NEAR(w.last_nav_frame().heading_deg, 90.0, 1e-6);
  EXPECT_NEAR(w.last_nav_frame().pitch_deg, 10.0, 1e-6);
  EXPECT_NEAR(w.last_nav_frame().roll_deg, -10.0, 1e-6);
}

}  // namespace
}  // namespace hilt::sim
