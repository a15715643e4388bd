#include "estimation/gyro_encoder.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <future>
#include <iterator>
#include <limits>
#include <numbers>

#include "core/angles.hpp"
#include "estimation/frame_periods.hpp"
#include "estimation/least_squares.hpp"
#include "estimation/rate_linearity.hpp"
#include "rins_io/messages.hpp"

namespace hilt::estimation {
namespace {

constexpr double kFrameS = 1.0 / rins_io::kNavRateHz;
constexpr double kLsbDeg = 360.0 / rins_io::kEncoderCountsPerRev;
constexpr int kMaxDense = 12;
constexpr double kRestCountsPerFrame = 3.0;

// Template of one transition: x(k) = cos(phi_out) * w(t_k), the heading offset per second of
// dt_ge; constant outside the ramp, so its increments live on the ramp only.
struct EventColumn {
  std::size_t transition = 0;  // index into Segmentation::transitions
  std::size_t ramp_first = 0, ramp_last = 0;
  double x_before = 0, x_after = 0;
  // Trapezoidal rate profile fitted to the encoder angle over the ramp (constant acceleration
  // between the corners t1, t2); falls back to central differences when it does not fit.
  bool model_ok = false;
  double t1 = 0, t2 = 0, w_before = 0, w_after = 0;
  std::size_t switch_sample = 0;  // first sample read in the new hysteresis state
  // whitening state
  bool active = false, finished = false;
  double prev_w = 0, peak = 0;
  std::size_t slot = 0;
};

struct NoiseModel {
  double rw_var_per_s = 0;  // heading random walk, deg^2/s
  double level_var = 0;     // white level noise while the inner axis moves, deg^2
};

}  // namespace

std::string GyroEncoderOptions::validate() const {
  if (harmonics < 0 || 4 + 2 * harmonics > kMaxDense) return "harmonics must be in 0..4";
  if (!(min_abs_cos_outer > 0 && min_abs_cos_outer <= 1)) return "min_abs_cos_outer in (0, 1]";
  if (!(rate_cluster_tolerance > 0)) return "rate_cluster_tolerance must be > 0";
  if (!(significance_sigma > 0)) return "significance_sigma must be > 0";
  if (!(min_p_value > 0 && min_p_value < 1)) return "min_p_value must be in (0, 1)";
  if (!(plot_span_s > 0)) return "plot_span_s must be > 0";
  if (!(fit_window_s <= 0 || fit_window_s >= 1)) return "fit_window_s must be 0 or >= 1";
  if (!(assumed_arw_dpsh >= 0 && std::isfinite(assumed_arw_dpsh)))
    return "assumed_arw_dpsh must be >= 0";
  return {};
}

namespace {

class RunFitter {
 public:
  // Fits the heading over samples [w0, w1] of `run` with the transitions `events` (their ramps
  // inside the window) as the event columns.
  RunFitter(const CaptureSeries& series, const Segmentation& seg, const InnerRun& run,
            const GyroEncoderOptions& opt, std::size_t w0, std::size_t w1,
            std::vector<std::size_t> events, double template_delay_s)
      : pts_(series.points),
        enc_(series.encoders),
        seg_(seg),
        run_(run),
        opt_(opt),
        events_(std::move(events)),
        template_delay_s_(template_delay_s) {
    w0_ = w0;
    w1_ = w1;
    cos_outer_ = std::cos(run.outer_deg * kDegToRad);
    dense_ = 3 + 2 * opt.harmonics;
    t_mid_ = 0.5 * (pts_[w0_].time_s + pts_[w1_].time_s);
    half_span_ = std::max(0.5 * (pts_[w1_].time_s - pts_[w0_].time_s), 1.0);
  }

  void fit(std::vector<InnerEvent>& events_out, HeadingRunFit& fit_out,
           const std::vector<int>& hysteresis_change) {
    hysteresis_change_ = &hysteresis_change;
    build_columns();
    // Pass 1: provisional noise from the encoder resolution and the ICD grade; the residual
    // levels of that fit give the random walk and the level noise; pass 2 is the GLS.
    // With an assumed noise (a prediction) that single pass is the answer.
    const bool assumed = opt_.assumed_arw_dpsh > 0;
    noise_.level_var = kLsbDeg * kLsbDeg / 12.0 * cos_outer_ * cos_outer_;
    noise_.rw_var_per_s = std::pow((assumed ? opt_.assumed_arw_dpsh : 0.0005) / 60.0, 2);
    accumulate();
    if (!assumed) {
      const NormalSolution first = solve_normal(normal_, rhs_);
      estimate_noise(first.beta);
      accumulate();
    }
    solve(events_out, fit_out, hysteresis_change);
  }

 private:
  double heading(std::size_t k) const { return rel_heading_[k - w0_]; }
  double inner_rad(std::size_t k) const { return enc_.inner_deg[k] * kDegToRad; }
  double rate_dps(std::size_t k) const {
    const std::size_t a = k > w0_ ? k - 1 : k, b = k < w1_ ? k + 1 : k;
    if (a == b) return 0;
    return (enc_.inner_deg[b] - enc_.inner_deg[a]) / (pts_[b].time_s - pts_[a].time_s);
  }
  bool moves(std::size_t i) const {  // interval (i-1, i)
    const double frames = frame_periods(pts_[i].time_s - pts_[i - 1].time_s);
    return std::abs(enc_.inner_deg[i] - enc_.inner_deg[i - 1]) >
           kRestCountsPerFrame * kLsbDeg * frames;
  }

  void build_columns() {
    rel_heading_.resize(w1_ - w0_ + 1);
    rel_heading_[0] = 0;
    for (std::size_t k = w0_ + 1; k <= w1_; ++k) {
      rel_heading_[k - w0_] =
          rel_heading_[k - 1 - w0_] + wrap_180(pts_[k].heading_deg - pts_[k - 1].heading_deg);
    }
    for (std::size_t ti : events_) {
      const InnerTransition& tr = seg_.transitions[ti];
      EventColumn col;
      col.transition = ti;
      col.ramp_first = std::max(tr.ramp_first, w0_);
      col.ramp_last = std::min(tr.ramp_last, w1_);
      col.x_before =
          tr.kind == TransitionKind::kStart ? 0.0 : cos_outer_ * rate_dps(col.ramp_first);
      col.x_after = tr.kind == TransitionKind::kStop ? 0.0 : cos_outer_ * rate_dps(col.ramp_last);
      if (tr.usable() && tr.pass_before >= 0) {
        col.x_before = cos_outer_ * tr.rate_before_dps;
      }
      if (tr.usable() && tr.pass_after >= 0) col.x_after = cos_outer_ * tr.rate_after_dps;
      col.slot = columns_.size();
      columns_.push_back(col);
      // The encoder's hysteresis jumps where the motion turns, a step in the heading of
      // cos(phi_out) h at that instant: one column per run carries it, so each event's ramp
      // column keeps only the delay part and the total step is unbiased for any mix of both.
      const int eta = (*hysteresis_change_)[ti];
      fit_ramp(columns_.back(), eta, tr.pivot);
      const std::size_t sw = columns_.back().switch_sample;
      if (eta != 0 && sw <= w1_ && sw > w0_) switches_.push_back({sw, eta * cos_outer_});
    }
    select_samples();
    level_moving_.assign(sel_.size(), 0);
    for (std::size_t i = 0; i < sel_.size(); ++i) {
      const std::size_t k = sel_[i];
      if ((k > w0_ && moves(k)) || (k < w1_ && moves(k + 1))) level_moving_[i] = 1;
    }
    // sin and cos of the inner angle once per kept sample (the harmonics come by recurrence).
    trig_.resize(2 * sel_.size());
    for (std::size_t i = 0; i < sel_.size(); ++i) {
      trig_[2 * i] = std::sin(inner_rad(sel_[i]));
      trig_[2 * i + 1] = std::cos(inner_rad(sel_[i]));
    }
    if (!switches_.empty()) {
      switch_step_.assign(sel_.size(), 0.0);
      for (const auto& [k, value] : switches_) {
        const auto it = std::lower_bound(sel_.begin(), sel_.end(), k);
        if (it != sel_.end() && it != sel_.begin()) switch_step_[it - sel_.begin()] += value;
      }
      hysteresis_col_ = dense_;
      ++dense_;
    }
  }

  // Full frame resolution around the ramps (where the stairs are), every kDecimation-th sample
  // elsewhere: increments over the skipped frames keep the same noise model (random walk over
  // their duration, quantisation at their ends), and the smooth nuisances lose nothing.
  void select_samples() {
    constexpr std::size_t kDecimation = 20, kRampPad = 64;
    std::vector<char> keep(w1_ - w0_ + 1, 0);
    for (std::size_t k = w0_; k <= w1_; k += kDecimation) keep[k - w0_] = 1;
    keep.back() = 1;
    for (const EventColumn& c : columns_) {
      const std::size_t a = c.ramp_first > w0_ + kRampPad ? c.ramp_first - kRampPad : w0_;
      const std::size_t b = std::min(w1_, c.ramp_last + kRampPad);
      for (std::size_t k = a; k <= b; ++k) keep[k - w0_] = 1;
    }
    sel_.clear();
    for (std::size_t k = w0_; k <= w1_; ++k) {
      if (keep[k - w0_]) sel_.push_back(k);
    }
  }

  double template_value(const EventColumn& c, std::size_t k) const {
    if (k <= c.ramp_first) return c.x_before;
    if (k >= c.ramp_last) return c.x_after;
    if (c.model_ok) {
      const double t = pts_[k].time_s;
      if (template_delay_s_ == 0) return cos_outer_ * ramp_rate(c, t);
      // The heading offset is phi(t + dt) - phi(t): the encoder-time angle model over the delay.
      return cos_outer_ *
             (ramp_angle(c, t, t - 1.0) - ramp_angle(c, t - template_delay_s_, t - 1.0)) /
             template_delay_s_;
    }
    return cos_outer_ * rate_dps(k);
  }

  static double ramp_rate(const EventColumn& c, double t) {
    if (t <= c.t1) return c.w_before;
    if (t >= c.t2) return c.w_after;
    return c.w_before + (c.w_after - c.w_before) * (t - c.t1) / (c.t2 - c.t1);
  }
  // Integral of the ramp rate from t_ref (before t1) to t.
  static double ramp_angle(const EventColumn& c, double t, double t_ref) {
    double v = c.w_before * (t - t_ref);
    if (t > c.t1) {
      const double u = std::min(t, c.t2) - c.t1;
      v += (c.w_after - c.w_before) * u * u / (2 * (c.t2 - c.t1));
    }
    if (t > c.t2) v += (c.w_after - c.w_before) * (t - c.t2);
    return v;
  }

  // The samples a ramp's model is fitted over: the ramp and 5 samples each side.
  struct RampWindow {
    std::size_t first = 0, last = 0;
    double t_ref = 0;  // the integrals of the rate start here
    int eta = 0;       // hysteresis change at the ramp: its jump is a third parameter
    std::size_t size() const { return last - first + 1; }
  };

  // Gauss-Newton on the corner times; offset, a scale (a first-harmonic encoder error is nearly
  // linear in the angle over a ramp) and, when the hysteresis state changes, the reading's jump are
  // solved in closed form. The jump's sample is chosen among those next to the pivot: the encoder
  // switches state when its own reading turns, which a delay of a few ms moves by a sample.
  void fit_ramp(EventColumn& c, int eta, std::size_t pivot) const {
    const std::size_t a = c.ramp_first, b = c.ramp_last;
    c.switch_sample = std::min(pivot + 1, w1_);
    if (b < a + 3) return;
    c.w_before = cos_outer_ != 0 ? c.x_before / cos_outer_ : 0;
    c.w_after = cos_outer_ != 0 ? c.x_after / cos_outer_ : 0;
    const double dw = c.w_after - c.w_before;
    if (std::abs(dw) < 1e-6) return;
    RampWindow win;
    win.first = a > w0_ + 5 ? a - 5 : w0_;
    win.last = std::min(w1_, b + 5);
    win.t_ref = pts_[win.first].time_s;
    win.eta = eta;
    const auto [t1_0, t2_0] = initial_corners(c, dw);
    double best_rms = std::numeric_limits<double>::infinity();
    EventColumn best = c;
    const std::size_t lo = std::max(win.first + 1, pivot > 1 ? pivot - 1 : 0);
    const std::size_t hi = eta != 0 ? std::min(win.last, pivot + 2) : lo;
    for (std::size_t sw = lo; sw <= hi; ++sw) {
      EventColumn m = c;
      m.t1 = t1_0;
      m.t2 = t2_0;
      if (!fit_corners(m, sw, win)) continue;
      Eigen::VectorXd r;
      ramp_residuals(m, sw, win, r);
      const double rms = std::sqrt(r.squaredNorm() / static_cast<double>(win.size()));
      if (rms < best_rms) {
        best_rms = rms;
        best = m;
        best.switch_sample = sw;
      }
    }
    c = best;
    c.model_ok = best_rms < 10 * kLsbDeg && c.t1 >= win.t_ref && c.t2 <= pts_[win.last].time_s;
  }

  // Corners where the rate leaves the plateau before and reaches the one after (10 % of the change
  // away), a frame outside each.
  std::pair<double, double> initial_corners(const EventColumn& c, double dw) const {
    const std::size_t a = c.ramp_first, b = c.ramp_last;
    std::size_t j1 = a, j2 = b;
    for (std::size_t j = a + 1; j < b; ++j) {
      if (std::abs(rate_dps(j) - c.w_before) > 0.1 * std::abs(dw)) {
        j1 = j;
        break;
      }
    }
    for (std::size_t j = b - 1; j > a; --j) {
      if (std::abs(rate_dps(j) - c.w_after) > 0.1 * std::abs(dw)) {
        j2 = j;
        break;
      }
    }
    const double t1_0 = pts_[j1].time_s - kFrameS;
    const double t2_0 = std::max(pts_[j2].time_s + kFrameS, t1_0 + 2 * kFrameS);
    return {t1_0, t2_0};
  }

  // Residuals of the encoder angle over the window about offset + scale * ramp angle (+ the jump
  // from sample sw), those three solved in closed form for the corners of `m`.
  void ramp_residuals(const EventColumn& m, std::size_t sw, const RampWindow& win,
                      Eigen::VectorXd& r) const {
    const std::vector<double>& phi = enc_.inner_deg;
    const std::size_t fa = win.first, fb = win.last;
    const std::size_t n = win.size();
    r.resize(static_cast<Eigen::Index>(n));
    Eigen::Matrix3d nn = Eigen::Matrix3d::Zero();
    Eigen::Vector3d bb = Eigen::Vector3d::Zero();
    Eigen::VectorXd f(static_cast<Eigen::Index>(n));
    for (std::size_t j = fa; j <= fb; ++j) {
      f(static_cast<Eigen::Index>(j - fa)) = ramp_angle(m, pts_[j].time_s, win.t_ref);
    }
    const int p = win.eta != 0 ? 3 : 2;
    for (std::size_t j = fa; j <= fb; ++j) {
      const Eigen::Vector3d x(1.0, f(static_cast<Eigen::Index>(j - fa)), j >= sw ? 1.0 : 0.0);
      nn += x * x.transpose();
      bb += x * phi[j];
    }
    Eigen::Vector3d coef = Eigen::Vector3d::Zero();
    coef.head(p) = nn.topLeftCorner(p, p).ldlt().solve(bb.head(p));
    for (std::size_t j = fa; j <= fb; ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j - fa);
      r(i) = phi[j] - coef(0) - coef(1) * f(i) - (j >= sw ? coef(2) : 0.0);
    }
  }

  // Gauss-Newton on m's corners t1, t2 (numeric Jacobian, steps clamped to 50 ms); false when a
  // step is not finite.
  bool fit_corners(EventColumn& m, std::size_t sw, const RampWindow& win) const {
    Eigen::VectorXd r, r1, r2;
    Eigen::MatrixXd jac(static_cast<Eigen::Index>(win.size()), 2);
    constexpr double kH = 1e-5;
    for (int iter = 0; iter < 30; ++iter) {
      ramp_residuals(m, sw, win, r);
      EventColumn m1 = m, m2 = m;
      m1.t1 += kH;
      m2.t2 += kH;
      ramp_residuals(m1, sw, win, r1);
      ramp_residuals(m2, sw, win, r2);
      jac.col(0) = (r1 - r) / kH;
      jac.col(1) = (r2 - r) / kH;
      const Eigen::Vector2d step = -(jac.transpose() * jac).ldlt().solve(jac.transpose() * r);
      if (!step.allFinite()) return false;
      m.t1 += std::clamp(step(0), -0.05, 0.05);
      m.t2 += std::clamp(step(1), -0.05, 0.05);
      if (m.t2 < m.t1 + 1e-4) m.t2 = m.t1 + 1e-4;
      if (std::abs(step(0)) < 1e-8 && std::abs(step(1)) < 1e-8) break;
    }
    return true;
  }

  // Residual heading levels of the first fit over each cruise: var(R(k+L) - R(k)) = s L + 2 q^2
  // for random walk s per frame and white level noise q^2 (encoder quantisation), fitted over
  // lags long enough that the quantisation pattern of a steady rate looks white.
  void estimate_noise(const Eigen::VectorXd& beta) {
    const std::size_t n = sel_.size();
    std::vector<double> level(n, 0.0);
    std::array<double, kMaxDense> z{};
    for (std::size_t i = 1; i < n; ++i) {
      dense_increments(i, z.data());
      double r = heading(sel_[i]) - heading(sel_[i - 1]);
      for (int j = 0; j < dense_; ++j) r -= z[j] * beta(j);
      for (const EventColumn& c : columns_) {
        if (sel_[i] > c.ramp_first && sel_[i - 1] < c.ramp_last) {
          r -= beta(dense_ + static_cast<Eigen::Index>(c.slot)) *
               (template_value(c, sel_[i]) - template_value(c, sel_[i - 1]));
        }
      }
      level[i] = level[i - 1] + r;
    }
    // Lags in kept samples inside the decimated cruise (about 20 frames each).
    constexpr std::array<std::size_t, 5> kLags{1, 2, 3, 4, 6};
    std::array<double, kLags.size()> sum{}, frames{};
    std::array<long, kLags.size()> count{};
    for (int p = run_.first_pass; p < run_.first_pass + run_.pass_count; ++p) {
      const InnerPass& pass = seg_.passes[static_cast<std::size_t>(p)];
      if (!pass.has_cruise()) continue;
      const auto first = std::lower_bound(sel_.begin(), sel_.end(), pass.cruise_first);
      const auto last = std::upper_bound(sel_.begin(), sel_.end(), pass.cruise_last);
      const std::size_t i0 = static_cast<std::size_t>(first - sel_.begin());
      const std::size_t i1 = static_cast<std::size_t>(last - sel_.begin());
      for (std::size_t li = 0; li < kLags.size(); ++li) {
        const std::size_t lag = kLags[li];
        for (std::size_t i = i0; i + lag < i1; ++i) {
          const double f =
              (pts_[sel_[i + lag]].time_s - pts_[sel_[i]].time_s) * rins_io::kNavRateHz;
          if (f < 8) continue;  // quantisation at the two ends no longer correlated
          const double d = level[i + lag] - level[i];
          sum[li] += d * d;
          frames[li] += f;
          ++count[li];
        }
      }
    }
    // Weighted LS of var(L) on [L, 2]: weights 1/var^2 (relative errors alike).
    Eigen::Matrix2d nn = Eigen::Matrix2d::Zero();
    Eigen::Vector2d bb = Eigen::Vector2d::Zero();
    int used = 0;
    for (std::size_t li = 0; li < kLags.size(); ++li) {
      if (count[li] < 100) continue;
      const double v = sum[li] / static_cast<double>(count[li]);
      if (!(v > 0)) continue;
      const Eigen::Vector2d x(frames[li] / static_cast<double>(count[li]), 2.0);
      nn += x * x.transpose() / (v * v);
      bb += x * v / (v * v);
      ++used;
    }
    if (used < 2) return;  // keep the provisional model
    const Eigen::Vector2d sol = nn.ldlt().solve(bb);
    const double nominal_q = kLsbDeg * kLsbDeg / 12.0 * cos_outer_ * cos_outer_;
    double s_frame = sol(0), q2 = sol(1);
    if (q2 < 0) {
      q2 = 0;
      s_frame = bb(0) / nn(0, 0);
    }
    if (s_frame < 1e-6 * nominal_q) {
      s_frame = 1e-6 * nominal_q;
    }
    noise_.level_var = q2;
    noise_.rw_var_per_s = s_frame / kFrameS;
  }

  // Increments of the dense columns between kept samples i-1 and i.
  void dense_increments(std::size_t i, double* z) const {
    const std::size_t k = sel_[i], kp = sel_[i - 1];
    const double dt = pts_[k].time_s - pts_[kp].time_s;
    const double tau1 = (pts_[k].time_s - t_mid_) / half_span_;
    const double tau0 = (pts_[kp].time_s - t_mid_) / half_span_;
    z[0] = dt;
    z[1] = tau1 * tau1 - tau0 * tau0;
    z[2] = inner_rad(k) - inner_rad(kp);
    const double s1 = trig_[2 * i], c1 = trig_[2 * i + 1];
    const double s0 = trig_[2 * (i - 1)], c0 = trig_[2 * (i - 1) + 1];
    double sh1 = s1, ch1 = c1, sh0 = s0, ch0 = c0;
    for (int h = 1; h <= opt_.harmonics; ++h) {
      z[1 + 2 * h] = sh1 - sh0;
      z[2 + 2 * h] = ch1 - ch0;
      const double n1 = sh1 * c1 + ch1 * s1, m1 = ch1 * c1 - sh1 * s1;
      const double n0 = sh0 * c0 + ch0 * s0, m0 = ch0 * c0 - sh0 * s0;
      sh1 = n1, ch1 = m1, sh0 = n0, ch0 = m0;
    }
    if (hysteresis_col_ >= 0) z[hysteresis_col_] = switch_step_[i];
  }

  // One pass: whitens every column with the bidiagonal Cholesky factor of the increments'
  // tridiagonal covariance and accumulates the normal equations; event columns are handled only
  // where they (or their whitened tails) are non-zero.
  void accumulate() {
    const std::size_t ne = columns_.size();
    const std::size_t p = static_cast<std::size_t>(dense_) + ne;
    normal_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
    rhs_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p));
    yy_ = 0;
    increments_ = 0;
    std::array<double, kMaxDense> z{}, w{}, w_prev{};
    double wy_prev = 0, d_prev = 0;
    // Dense rows (whitened columns and heading) are buffered and added to the normal matrix a
    // block at a time (one matrix product instead of a scalar update per sample).
    constexpr Eigen::Index kBlockRows = 512;
    Eigen::MatrixXd block(kBlockRows, dense_ + 1);
    Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(dense_ + 1, dense_ + 1);
    Eigen::Index rows = 0;
    std::vector<std::size_t> active;
    std::size_t next_event = 0;
    std::vector<std::size_t> order(ne);
    for (std::size_t i = 0; i < ne; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return columns_[a].ramp_first < columns_[b].ramp_first;
    });
    std::vector<double> w_event(ne, 0.0);
    const int pd = dense_;
    for (std::size_t i = 1; i < sel_.size(); ++i) {
      const std::size_t k = sel_[i], kp = sel_[i - 1];
      const double dt = pts_[k].time_s - pts_[kp].time_s;
      const double r1 = level_moving_[i] ? noise_.level_var : 0.0;
      const double r0 = level_moving_[i - 1] ? noise_.level_var : 0.0;
      const double sigma_kk = noise_.rw_var_per_s * dt + r0 + r1;
      const double l = i > 1 ? -r0 / d_prev : 0.0;
      const double d = std::sqrt(std::max(sigma_kk - l * l, 1e-30));
      dense_increments(i, z.data());
      for (int j = 0; j < pd; ++j) w[j] = (z[j] - l * w_prev[j]) / d;
      const double zy = heading(k) - heading(kp);
      const double wy = (zy - l * wy_prev) / d;
      for (int a = 0; a < pd; ++a) block(rows, a) = w[a];
      block(rows, pd) = wy;
      if (++rows == kBlockRows) {
        augmented.selfadjointView<Eigen::Lower>().rankUpdate(block.transpose());
        rows = 0;
      }
      ++increments_;

      while (next_event < ne && columns_[order[next_event]].ramp_first + 1 <= k) {
        EventColumn& c = columns_[order[next_event]];
        c.active = true;
        c.prev_w = 0;
        c.peak = 0;
        active.push_back(order[next_event]);
        ++next_event;
      }
      for (std::size_t e : active) {
        EventColumn& c = columns_[e];
        const double ze = kp < c.ramp_last ? template_value(c, k) - template_value(c, kp) : 0.0;
        const double we = (ze - l * c.prev_w) / d;
        c.prev_w = we;
        c.peak = std::max(c.peak, std::abs(we));
        w_event[e] = we;
        const Eigen::Index col = pd + static_cast<Eigen::Index>(e);
        for (int a = 0; a < pd; ++a) normal_(col, a) += we * w[a];
        rhs_(col) += we * wy;
      }
      for (std::size_t x = 0; x < active.size(); ++x) {
        for (std::size_t y = 0; y <= x; ++y) {
          const Eigen::Index cx = pd + static_cast<Eigen::Index>(active[x]);
          const Eigen::Index cy = pd + static_cast<Eigen::Index>(active[y]);
          const double v = w_event[active[x]] * w_event[active[y]];
          normal_(cx, cy) += v;
          if (cx != cy) normal_(cy, cx) += v;
        }
      }
      // Retire events whose whitened tail has died out.
      std::erase_if(active, [&](std::size_t e) {
        const EventColumn& c = columns_[e];
        return k > c.ramp_last && std::abs(c.prev_w) <= 1e-12 * c.peak;
      });
      w_prev = w;
      wy_prev = wy;
      d_prev = d;
    }
    if (rows > 0) {
      augmented.selfadjointView<Eigen::Lower>().rankUpdate(block.topRows(rows).transpose());
    }
    const Eigen::MatrixXd full = augmented.selfadjointView<Eigen::Lower>();
    normal_.topLeftCorner(pd, pd) = full.topLeftCorner(pd, pd);
    rhs_.head(pd) = full.col(pd).head(pd);
    yy_ = full(pd, pd);
    for (std::size_t e = 0; e < ne; ++e) {
      const Eigen::Index col = pd + static_cast<Eigen::Index>(e);
      for (int a = 0; a < pd; ++a) normal_(a, col) = normal_(col, a);
    }
  }

  // Nuisance slope of the heading model at sample k for inner rate w (deg/s).
  double nuisance_slope(const Eigen::VectorXd& beta, std::size_t k, double rate) const {
    const double tau = (pts_[k].time_s - t_mid_) / half_span_;
    const double w_rad = rate * kDegToRad;
    const double a = inner_rad(k);
    double s = beta(0) + beta(1) * 2 * tau / half_span_ + beta(2) * w_rad;
    for (int h = 1; h <= opt_.harmonics; ++h) {
      s += w_rad * h * (beta(1 + 2 * h) * std::cos(h * a) - beta(2 + 2 * h) * std::sin(h * a));
    }
    return s;
  }

  FitLine local_line(std::size_t from, std::size_t to, double t_ref, double slope) const {
    FitLine line;
    line.from_s = pts_[from].time_s;
    line.to_s = pts_[to].time_s;
    line.slope = slope;
    double sum = 0;
    for (std::size_t k = from; k <= to; ++k) sum += heading(k) - slope * (pts_[k].time_s - t_ref);
    line.level = pts_[w0_].heading_deg + sum / static_cast<double>(to - from + 1);
    return line;
  }

  void solve(std::vector<InnerEvent>& events_out, HeadingRunFit& fit,
             const std::vector<int>& hysteresis_change) {
    const NormalSolution sol = solve_normal(normal_, rhs_);
    const double chi2 =
        std::max(0.0, yy_ - 2 * sol.beta.dot(rhs_) + sol.beta.dot(normal_ * sol.beta));
    const int dof = std::max(1, increments_ - sol.rank);
    const double scale = opt_.assumed_arw_dpsh > 0 ? 1.0 : chi2 / dof;
    set_run_fit(sol, scale, fit);
    for (const EventColumn& c : columns_) {
      const InnerTransition& tr = seg_.transitions[c.transition];
      if (!tr.usable()) continue;
      InnerEvent ev;
      if (!event_stair(c, tr, hysteresis_change[c.transition], sol, scale, ev)) continue;
      ev.window_start_s = fit.start_s;
      ev.window_end_s = fit.end_s;
      set_plot_lines(c, tr, sol.beta, ev);
      events_out.push_back(ev);
    }
  }

  // The run's nuisance parameters; standard errors scaled by chi^2 per degree of freedom.
  void set_run_fit(const NormalSolution& sol, double scale, HeadingRunFit& fit) const {
    const Eigen::VectorXd& b = sol.beta;
    fit.start_s = pts_[w0_].time_s;
    fit.end_s = pts_[w1_].time_s;
    fit.outer_deg = run_.outer_deg;
    fit.drift_dps = b(0);
    fit.drift_stderr_dps = std::sqrt(std::max(0.0, sol.covariance(0, 0) * scale));
    fit.curvature_deg = b(1);
    fit.scale_factor = b(2);
    if (opt_.harmonics >= 1) {
      fit.harmonic1_deg = std::hypot(b(3), b(4));
      fit.harmonic1_phase_deg = std::atan2(b(4), b(3)) / kDegToRad;
    }
    if (opt_.harmonics >= 2) fit.harmonic2_deg = std::hypot(b(5), b(6));
    if (hysteresis_col_ >= 0) {
      fit.hysteresis_deg = b(hysteresis_col_);
      fit.hysteresis_stderr_deg =
          std::sqrt(std::max(0.0, sol.covariance(hysteresis_col_, hysteresis_col_) * scale));
    }
    fit.arw_dpsh = std::sqrt(noise_.rw_var_per_s) * 60.0;
    fit.level_noise_deg = std::sqrt(noise_.level_var);
    fit.chi2_per_dof = scale;
    fit.increments = increments_;
  }

  // The event's stair 2 w beta_e + c h_run and its variance from the joint covariance, into `ev`
  // with its kind, times, rate and directions; false when it has no usable variance.
  bool event_stair(const EventColumn& c, const InnerTransition& tr, int eta,
                   const NormalSolution& sol, double scale, InnerEvent& ev) const {
    const Eigen::Index col = dense_ + static_cast<Eigen::Index>(c.slot);
    const double rate_ref = tr.kind == TransitionKind::kTurnRound
                                ? 0.5 * (std::abs(tr.rate_after_dps) + std::abs(tr.rate_before_dps))
                            : tr.kind == TransitionKind::kStart ? std::abs(tr.rate_after_dps)
                                                                : std::abs(tr.rate_before_dps);
    const double d_rate_signed = tr.rate_after_dps - tr.rate_before_dps;
    const double c_h = d_rate_signed != 0 ? 2 * rate_ref * eta / d_rate_signed : 0;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(sol.beta.size());
    a(col) = 2 * rate_ref;
    if (hysteresis_col_ >= 0 && eta != 0) a(hysteresis_col_) = c_h;
    const double stair = a.dot(sol.beta);
    // Floor: the step is a difference of two quantised levels; at a steady rate the
    // quantisation error is a deterministic pattern that no fit averages away completely.
    const double step_per_stair = std::abs(c.x_after - c.x_before) / (2 * rate_ref);
    const double floor_var_stair =
        step_per_stair > 0
            ? kLsbDeg * kLsbDeg / 6.0 * cos_outer_ * cos_outer_ / (step_per_stair * step_per_stair)
            : 0.0;
    const double var_stair = a.dot(sol.covariance * a) * scale + floor_var_stair;
    const double var = var_stair / (4 * rate_ref * rate_ref);
    if (!(var > 0) || !std::isfinite(var) || !(rate_ref > 0)) return false;
    ev.kind = transition_name(tr.kind);
    ev.time_s = pts_[tr.pivot].time_s;
    ev.ramp_start_s = pts_[c.ramp_first].time_s;
    ev.ramp_end_s = pts_[c.ramp_last].time_s;
    ev.rate_dps = rate_ref;
    ev.dir_before = tr.dir_before;
    ev.dir_after = tr.dir_after;
    ev.outer_deg = run_.outer_deg;
    ev.cos_outer = cos_outer_;
    ev.hysteresis_change = eta;
    ev.hysteresis_coeff = c_h;
    ev.delay_s = stair / (2 * rate_ref);  // the event's whole step, expressed as a delay
    ev.delay_stderr_s = std::sqrt(var);
    ev.step_deg = ev.delay_s * (c.x_after - c.x_before);
    ev.step_stderr_deg = ev.delay_stderr_s * std::abs(c.x_after - c.x_before);
    ev.stair_deg = stair;
    ev.stair_stderr_deg = 2 * rate_ref * ev.delay_stderr_s;
    return true;
  }

  // The heading lines before and after the ramp, over plot_span_s each side, for the report.
  void set_plot_lines(const EventColumn& c, const InnerTransition& tr, const Eigen::VectorXd& b,
                      InnerEvent& ev) const {
    const double t_ref = ev.time_s;
    const double span = opt_.plot_span_s;
    std::size_t from = c.ramp_first;
    while (from > w0_ && pts_[c.ramp_first].time_s - pts_[from - 1].time_s <= span) --from;
    std::size_t to = c.ramp_last;
    while (to < w1_ && pts_[to + 1].time_s - pts_[c.ramp_last].time_s <= span) ++to;
    ev.before =
        local_line(from, c.ramp_first, t_ref, nuisance_slope(b, c.ramp_first, tr.rate_before_dps));
    ev.after =
        local_line(c.ramp_last, to, t_ref, nuisance_slope(b, c.ramp_last, tr.rate_after_dps));
  }

  const std::vector<NavPoint>& pts_;
  const EncoderTracks& enc_;
  const Segmentation& seg_;
  const InnerRun& run_;
  const GyroEncoderOptions& opt_;
  std::vector<std::size_t> events_;
  std::vector<double> trig_;  // sin, cos of the inner angle per sample
  std::size_t w0_ = 0, w1_ = 0;
  double cos_outer_ = 1, t_mid_ = 0, half_span_ = 1;
  double template_delay_s_ = 0;  // delay the template integrates over (0: the rate itself)
  const std::vector<int>* hysteresis_change_ = nullptr;
  std::vector<double> switch_step_;  // per kept increment: sum of eta cos(phi_out) at switches
  std::vector<std::pair<std::size_t, double>> switches_;  // sample, eta cos(phi_out)
  std::vector<std::size_t> sel_;                          // kept samples, increasing
  int hysteresis_col_ = -1;
  int dense_ = 0;
  std::vector<double> rel_heading_;
  std::vector<char> level_moving_;
  std::vector<EventColumn> columns_;
  NoiseModel noise_;
  Eigen::MatrixXd normal_;
  Eigen::VectorXd rhs_;
  double yy_ = 0;
  int increments_ = 0;
};

// Beyond this first estimate of |dt_ge| the templates are refitted with it: the heading offset is
// phi(t + dt) - phi(t), not dt w(t), and the difference (second order in dt over the ramp's
// corners) starts to show against the delay's standard error.
constexpr double kTemplateRefitDelayS = 5e-4;

// Hysteresis state per the ICD: before any motion the encoder behaves as after forward motion;
// the state changes when motion starts in the other direction. Per transition: the new state
// (+1, -1) where it changes, else 0.
std::vector<int> hysteresis_changes(const Segmentation& seg) {
  std::vector<int> change(seg.transitions.size(), 0);
  int last_dir = 1;
  for (std::size_t i = 0; i < seg.transitions.size(); ++i) {
    const int d = seg.transitions[i].dir_after;
    if (d != 0 && d != last_dir) {
      change[i] = d;
      last_dir = d;
    }
  }
  return change;
}

std::vector<std::size_t> transitions_of_run(const Segmentation& seg, std::size_t run) {
  std::vector<std::size_t> in_run;
  for (std::size_t i = 0; i < seg.transitions.size(); ++i) {
    if (seg.transitions[i].run == run) in_run.push_back(i);
  }
  return in_run;
}

// What every heading fit of one pass over the capture shares.
struct FitPass {
  const CaptureSeries& series;
  const Segmentation& seg;
  const GyroEncoderOptions& opt;
  const std::vector<int>& hysteresis_change;
  double template_delay_s = 0;  // 0: the templates are the rate itself
};

// What the fits of one inner run give: its events, heading fits and notes, in time order.
struct RunOutput {
  std::vector<InnerEvent> events;
  std::vector<HeadingRunFit> runs;
  std::vector<std::string> notes;
};

// One joint heading model over samples [w0, w1] of `run` with the transitions `events`.
void fit_window(const FitPass& pass, const InnerRun& run, std::size_t w0, std::size_t w1,
                std::vector<std::size_t> events, RunOutput& result) {
  HeadingRunFit fit;
  RunFitter fitter(pass.series, pass.seg, run, pass.opt, w0, w1, std::move(events),
                   pass.template_delay_s);
  fitter.fit(result.events, fit, pass.hysteresis_change);
  result.runs.push_back(fit);
}

// One local model per usable transition of the run: the window reaches fit_window_s beyond the
// ramp on each side, never into the ramps of the neighbouring transitions.
void fit_transitions_locally(const FitPass& pass, const InnerRun& run,
                             const std::vector<std::size_t>& in_run, RunOutput& result) {
  const Segmentation& seg = pass.seg;
  const std::vector<NavPoint>& pts = pass.series.points;
  for (std::size_t j = 0; j < in_run.size(); ++j) {
    const InnerTransition& tr = seg.transitions[in_run[j]];
    if (!tr.usable()) continue;
    std::size_t lo = run.window_first, hi = run.window_last;
    if (j > 0) lo = std::max(lo, seg.transitions[in_run[j - 1]].ramp_last);
    if (j + 1 < in_run.size()) hi = std::min(hi, seg.transitions[in_run[j + 1]].ramp_first);
    const double t_lo = pts[tr.ramp_first].time_s - pass.opt.fit_window_s;
    const double t_hi = pts[tr.ramp_last].time_s + pass.opt.fit_window_s;
    std::size_t w0 = tr.ramp_first, w1 = tr.ramp_last;
    while (w0 > lo && pts[w0 - 1].time_s >= t_lo) --w0;
    while (w1 < hi && pts[w1 + 1].time_s <= t_hi) ++w1;
    if (w1 <= w0 + 10) continue;
    fit_window(pass, run, w0, w1, {in_run[j]}, result);
  }
}

void fit_inner_run(const FitPass& pass, std::size_t r, RunOutput& result) {
  const InnerRun& run = pass.seg.inner_runs[r];
  const double c = std::cos(run.outer_deg * kDegToRad);
  const double t0 = pass.series.points[run.first].time_s;
  if (std::abs(c) < pass.opt.min_abs_cos_outer) {
    result.notes.push_back("inner run at t=" + std::to_string(t0) +
                           " s skipped: inner axis nearly horizontal (outer " +
                           std::to_string(run.outer_deg) + " deg)");
    return;
  }
  const std::vector<std::size_t> in_run = transitions_of_run(pass.seg, r);
  if (pass.opt.fit_window_s > 0) {
    fit_transitions_locally(pass, run, in_run, result);
    return;
  }
  if (run.window_last <= run.window_first + 10) return;
  fit_window(pass, run, run.window_first, run.window_last, in_run, result);
}

// Every inner run afresh: events, runs and notes. The runs' fits are independent of each other:
// two threads take them in turn, each run's output has its own slot, and the slots are joined in
// the order of the runs (the same result whichever thread fitted a run).
void fit_inner_runs(const FitPass& pass, GyroEncoderResult& result) {
  const std::size_t n = pass.seg.inner_runs.size();
  std::vector<RunOutput> outputs(n);
  std::atomic<std::size_t> next{0};
  const auto fit_some = [&] {
    for (std::size_t r = next++; r < n; r = next++) fit_inner_run(pass, r, outputs[r]);
  };
  auto helper = std::async(std::launch::async, fit_some);
  fit_some();
  helper.get();
  result.events.clear();
  result.runs.clear();
  result.notes.clear();
  for (RunOutput& out : outputs) {
    std::move(out.events.begin(), out.events.end(), std::back_inserter(result.events));
    std::move(out.runs.begin(), out.runs.end(), std::back_inserter(result.runs));
    std::move(out.notes.begin(), out.notes.end(), std::back_inserter(result.notes));
  }
}

void note_unusable_transitions(const CaptureSeries& series, const Segmentation& seg,
                               GyroEncoderResult& result) {
  for (const InnerTransition& tr : seg.transitions) {
    if (tr.usable()) continue;
    std::string why = "no constant-rate plateau on both sides";
    if (tr.why_unusable == Unusable::kOuterMoved) why = "the outer axis moved during its run";
    if (tr.why_unusable == Unusable::kNavGap) {
      why = "no NAV for " + std::to_string(tr.nav_gap_s) + " s over its ramp";
    }
    result.notes.push_back(std::string(transition_name(tr.kind)) + " at t=" +
                           std::to_string(series.points[tr.pivot].time_s) + " s skipped: " + why);
  }
}

}  // namespace

std::optional<GyroEncoderResult> estimate_gyro_encoder(const CaptureSeries& series,
                                                       const Segmentation& seg,
                                                       const GyroEncoderOptions& opt,
                                                       std::string& reason) {
  GyroEncoderResult result;
  const std::vector<int> change = hysteresis_changes(seg);
  FitPass pass{series, seg, opt, change, 0.0};
  fit_inner_runs(pass, result);
  note_unusable_transitions(series, seg, result);
  if (result.events.empty()) {
    reason = seg.transitions.empty() ? "no inner-axis motion in the capture"
                                     : "no inner transition between constant-rate plateaus";
    return std::nullopt;
  }
  fit_across_rates(result, opt);
  if (std::abs(result.delay_s) > kTemplateRefitDelayS) {
    pass.template_delay_s = result.delay_s;
    fit_inner_runs(pass, result);  // (the notes of the first pass go with it)
    if (!result.events.empty()) fit_across_rates(result, opt);
  }
  return result;
}

}  // namespace hilt::estimation
