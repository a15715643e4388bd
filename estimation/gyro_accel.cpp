#include "estimation/gyro_accel.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/angles.hpp"
#include "estimation/gravity.hpp"
#include "estimation/least_squares.hpp"

namespace hilt::estimation {
namespace {

constexpr int kSideCols = 4;              // tau, tau^2, int cos(inner), int sin(inner)
constexpr int kCols = 2 * kSideCols + 1;  // + the step

struct Side {
  std::size_t first = 0, last = 0;
  bool modulation = false;  // the inner axis turned enough to fit the modulated bias terms
};

class FlipFitter {
 public:
  FlipFitter(const CaptureSeries& series, const Segmentation& seg, const GyroAccelOptions& opt)
      : pts_(series.points),
        enc_(series.encoders),
        pitch_(series.pitch_deg),
        seg_(seg),
        opt_(opt) {}

  // Returns false (with a note) when the flip cannot be used.
  bool fit(std::size_t move_index, double gravity, FlipEvent& out, std::string& note) {
    const OuterMove& mv = seg_.outer_moves[move_index];
    Bridge bridge = bridge_ends(mv);
    Side before, after;
    side_windows(move_index, bridge, before, after);
    const double span_before = pts_[before.last].time_s - pts_[before.first].time_s;
    const double span_after = pts_[after.last].time_s - pts_[after.first].time_s;
    if (span_before < opt_.min_window_s || span_after < opt_.min_window_s) {
      note = "flip at t=" + std::to_string(pts_[mv.first].time_s) + " s skipped: less than " +
             std::to_string(opt_.min_window_s) + " s of data before or after it";
      return false;
    }
    before.modulation = inner_span_deg(before) > 90.0;
    after.modulation = inner_span_deg(after) > 90.0;
    const auto [heading, pitch] = step_direction(before);
    t_ref_ = mv.mid_s;
    scale_s_ = opt_.fit_window_s;

    // Normal equations: increments of each side, plus the bridge increment over the flip.
    Eigen::MatrixXd n = Eigen::MatrixXd::Zero(kCols, kCols);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(kCols);
    double yy = 0;
    int rows = 0;
    accumulate(before, 0, n, b, yy, rows);
    accumulate(after, kSideCols, n, b, yy, rows);
    add_bridge(bridge, before, after, n, b, yy, rows);

    const NormalSolution sol = solve_normal(n, b);
    const double chi2 = std::max(0.0, yy - 2 * sol.beta.dot(b) + sol.beta.dot(n * sol.beta));
    const int dof = std::max(1, rows - sol.rank);
    const double vrw_var = opt_.assumed_vrw_mps_per_rts > 0  // (m/s)^2 per second
                               ? opt_.assumed_vrw_mps_per_rts * opt_.assumed_vrw_mps_per_rts
                               : chi2 / dof;
    set_flip(mv, heading, sol, vrw_var, out);
    out.gain_mps_per_s = gravity * std::cos(pitch) * mv.angle_deg * kDegToRad;
    bias_coefficients(bridge.start, bridge.end, out);
    const double slope_b = side_slope(sol.beta, 0, before, bridge.start);
    const double slope_a = side_slope(sol.beta, kSideCols, after, bridge.end);
    out.before = local_line(before.last, -1, slope_b);
    out.after = local_line(after.first, +1, slope_a);
    return true;
  }

 private:
  // The samples the bridge increment spans: rest, a margin away from the outer motion.
  struct Bridge {
    std::size_t start = 0, end = 0;
  };

  Bridge bridge_ends(const OuterMove& mv) const {
    const double t_first = pts_[mv.first].time_s, t_last = pts_[mv.last].time_s;
    std::size_t s = mv.first, e = mv.last;
    while (s > 0 && t_first - pts_[s].time_s < opt_.margin_s) --s;
    while (e + 1 < pts_.size() && pts_[e].time_s - t_last < opt_.margin_s) ++e;
    return {s, e};
  }

  // Up to fit_window_s of data each side of the bridge, never into another outer move.
  void side_windows(std::size_t move_index, const Bridge& bridge, Side& before, Side& after) const {
    const double lo_t = move_index > 0
                            ? pts_[seg_.outer_moves[move_index - 1].last].time_s + opt_.margin_s
                            : pts_.front().time_s;
    const double hi_t = move_index + 1 < seg_.outer_moves.size()
                            ? pts_[seg_.outer_moves[move_index + 1].first].time_s - opt_.margin_s
                            : pts_.back().time_s;
    const std::size_t s = bridge.start, e = bridge.end;
    before.last = s;
    before.first = s;
    while (before.first > 0 && pts_[before.first - 1].time_s >= lo_t &&
           pts_[s].time_s - pts_[before.first - 1].time_s <= opt_.fit_window_s) {
      --before.first;
    }
    after.first = e;
    after.last = e;
    while (after.last + 1 < pts_.size() && pts_[after.last + 1].time_s <= hi_t &&
           pts_[after.last + 1].time_s - pts_[e].time_s <= opt_.fit_window_s) {
      ++after.last;
    }
  }

  // Direction of the step: horizontal, perpendicular to the outer axis (body y), from the mean
  // heading before the flip (into ue_, un_); returns that heading and the mean pitch, rad.
  std::pair<double, double> step_direction(const Side& before) {
    double sin_sum = 0, cos_sum = 0, pitch_sum = 0;
    for (std::size_t k = before.first; k <= before.last; ++k) {
      sin_sum += std::sin(pts_[k].heading_deg * kDegToRad);
      cos_sum += std::cos(pts_[k].heading_deg * kDegToRad);
      pitch_sum += pitch_[k];
    }
    const double heading = std::atan2(sin_sum, cos_sum);
    const double pitch =
        pitch_sum / static_cast<double>(before.last - before.first + 1) * kDegToRad;
    ue_ = std::cos(heading);
    un_ = -std::sin(heading);
    return {heading, pitch};
  }

  // The bridge increment over the flip: both sides' polynomial and modulated-bias terms from their
  // ends to mid-flip, and the step.
  void add_bridge(const Bridge& bridge, const Side& before, const Side& after, Eigen::MatrixXd& n,
                  Eigen::VectorXd& b, double& yy, int& rows) const {
    const std::size_t s = bridge.start, e = bridge.end;
    Eigen::Matrix<double, kCols, 1> x = Eigen::Matrix<double, kCols, 1>::Zero();
    const double tau_s = tau(s), tau_m = 0.0, tau_e = tau(e);  // mid-flip is t_ref_
    for (int j = 1; j <= 2; ++j) {
      x(j - 1) = std::pow(tau_m, j) - std::pow(tau_s, j);
      x(kSideCols + j - 1) = std::pow(tau_e, j) - std::pow(tau_m, j);
    }
    const double a_s = enc_.inner_deg[s] * kDegToRad;
    const double a_e = enc_.inner_deg[e] * kDegToRad;
    const double dt_b = t_ref_ - pts_[s].time_s;
    const double dt_a = pts_[e].time_s - t_ref_;
    if (before.modulation) {
      x(2) = std::cos(a_s) * dt_b;
      x(3) = std::sin(a_s) * dt_b;
    }
    if (after.modulation) {
      x(kSideCols + 2) = std::cos(a_e) * dt_a;
      x(kSideCols + 3) = std::sin(a_e) * dt_a;
    }
    x(kCols - 1) = 1.0;
    const double bridge_dt = pts_[e].time_s - pts_[s].time_s;
    const double bridge_y = velocity(e) - velocity(s);
    n += x * x.transpose() / bridge_dt;
    b += x * bridge_y / bridge_dt;
    yy += bridge_y * bridge_y / bridge_dt;
    ++rows;
  }

  // The flip's geometry, step and its error into `out`.
  void set_flip(const OuterMove& mv, double heading, const NormalSolution& sol, double vrw_var,
                FlipEvent& out) const {
    out.start_s = pts_[mv.first].time_s;
    out.end_s = pts_[mv.last].time_s;
    out.mid_s = t_ref_;
    out.rate_dps = mv.rate_dps;
    out.angle_deg = mv.angle_deg;
    out.start_outer_deg = mv.start_deg;
    out.heading_deg = std::fmod(heading / kDegToRad + 360.0, 360.0);
    out.direction_east = ue_;
    out.direction_north = un_;
    out.stair_mps = sol.beta(kCols - 1);
    // Floor: noise-free (ideal) captures would otherwise get infinite weights.
    constexpr double kMinStderrMps = 1e-7;
    out.stderr_mps = std::max(
        kMinStderrMps, std::sqrt(std::max(0.0, sol.covariance(kCols - 1, kCols - 1) * vrw_var)));
    out.vrw_mps_per_rts = std::sqrt(vrw_var);
  }

  double velocity(std::size_t k) const {
    return pts_[k].vel_east_mps * ue_ + pts_[k].vel_north_mps * un_;
  }
  double tau(std::size_t k) const { return (pts_[k].time_s - t_ref_) / scale_s_; }
  double inner_span_deg(const Side& side) const {
    const auto first = enc_.inner_deg.begin() + static_cast<std::ptrdiff_t>(side.first);
    const auto last = enc_.inner_deg.begin() + static_cast<std::ptrdiff_t>(side.last) + 1;
    const auto [lo, hi] = std::minmax_element(first, last);
    return *hi - *lo;
  }

  // Velocity random walk: increments white with variance proportional to their duration.
  void accumulate(const Side& side, int offset, Eigen::MatrixXd& n, Eigen::VectorXd& b, double& yy,
                  int& rows) const {
    Eigen::Matrix<double, kSideCols, kSideCols> ns =
        Eigen::Matrix<double, kSideCols, kSideCols>::Zero();
    Eigen::Matrix<double, kSideCols, 1> bs = Eigen::Matrix<double, kSideCols, 1>::Zero();
    Eigen::Matrix<double, kSideCols, 1> z;
    for (std::size_t k = side.first + 1; k <= side.last; ++k) {
      const double dt = pts_[k].time_s - pts_[k - 1].time_s;
      const double t1 = tau(k), t0 = tau(k - 1);
      z(0) = t1 - t0;
      z(1) = t1 * t1 - t0 * t0;
      if (side.modulation) {
        const double a = 0.5 * (enc_.inner_deg[k] + enc_.inner_deg[k - 1]) * kDegToRad;
        z(2) = std::cos(a) * dt;
        z(3) = std::sin(a) * dt;
      } else {
        z(2) = z(3) = 0;
      }
      const double y = velocity(k) - velocity(k - 1);
      const double w = 1.0 / dt;
      ns.selfadjointView<Eigen::Lower>().rankUpdate(z, w);
      bs += w * y * z;
      yy += w * y * y;
      ++rows;
    }
    n.block<kSideCols, kSideCols>(offset, offset) += ns.selfadjointView<Eigen::Lower>();
    b.segment<kSideCols>(offset) += bs;
  }

  double side_slope(const Eigen::VectorXd& beta, int offset, const Side& side,
                    std::size_t k) const {
    const double t = tau(k);
    double slope = (beta(offset) + 2 * beta(offset + 1) * t) / scale_s_;
    if (side.modulation) {
      const double a = enc_.inner_deg[k] * kDegToRad;
      slope += beta(offset + 2) * std::cos(a) + beta(offset + 3) * std::sin(a);
    }
    return slope;
  }

  // The accelerometer-bias terms the piecewise-linear extrapolation misses during the flip: with
  // the bias b' in the outer-rotating frame, the velocity error rate along x_b is
  // b'_x cos(theta) + b'_z sin(theta) (theta the outer angle).
  void bias_coefficients(std::size_t s, std::size_t e, FlipEvent& out) const {
    const std::vector<double>& outer = enc_.outer_deg;
    double int_cos = 0, int_sin = 0;
    for (std::size_t k = s + 1; k <= e; ++k) {
      const double dt = pts_[k].time_s - pts_[k - 1].time_s;
      const double a = 0.5 * (outer[k] + outer[k - 1]) * kDegToRad;
      int_cos += std::cos(a) * dt;
      int_sin += std::sin(a) * dt;
    }
    const double th_s = outer[s] * kDegToRad, th_e = outer[e] * kDegToRad;
    const double dt_b = t_ref_ - pts_[s].time_s;
    const double dt_a = pts_[e].time_s - t_ref_;
    out.bias_coeff_x_s = int_cos - std::cos(th_s) * dt_b - std::cos(th_e) * dt_a;
    out.bias_coeff_z_s = int_sin - std::sin(th_s) * dt_b - std::sin(th_e) * dt_a;
  }

  FitLine local_line(std::size_t edge, int side, double slope) const {
    FitLine line;
    line.slope = slope;
    std::size_t from = edge, to = edge;
    if (side < 0) {
      while (from > 0 && pts_[edge].time_s - pts_[from - 1].time_s <= opt_.plot_span_s) --from;
    } else {
      while (to + 1 < pts_.size() && pts_[to + 1].time_s - pts_[edge].time_s <= opt_.plot_span_s) {
        ++to;
      }
    }
    line.from_s = pts_[from].time_s;
    line.to_s = pts_[to].time_s;
    double sum = 0;
    for (std::size_t k = from; k <= to; ++k) sum += velocity(k) - slope * (pts_[k].time_s - t_ref_);
    line.level = sum / static_cast<double>(to - from + 1);
    return line;
  }

  const std::vector<NavPoint>& pts_;
  const EncoderTracks& enc_;
  const std::vector<float>& pitch_;
  const Segmentation& seg_;
  const GyroAccelOptions& opt_;
  double ue_ = 1, un_ = 0, t_ref_ = 0, scale_s_ = 60;
};

}  // namespace

std::string GyroAccelOptions::validate() const {
  if (!(fit_window_s > 0)) return "fit_window_s must be > 0";
  if (!(min_window_s > 0 && min_window_s <= fit_window_s)) {
    return "min_window_s must be in (0, fit_window_s]";
  }
  if (!(margin_s >= 0)) return "margin_s must be >= 0";
  if (!(min_angle_deg > 0)) return "min_angle_deg must be > 0";
  if (!(min_p_value > 0 && min_p_value < 1)) return "min_p_value must be in (0, 1)";
  if (!(plot_span_s > 0)) return "plot_span_s must be > 0";
  if (!(assumed_vrw_mps_per_rts >= 0 && std::isfinite(assumed_vrw_mps_per_rts)))
    return "assumed_vrw_mps_per_rts must be >= 0";
  return {};
}

std::optional<GyroAccelResult> estimate_gyro_accel(const CaptureSeries& series,
                                                   const Segmentation& seg,
                                                   const GyroAccelOptions& opt,
                                                   std::string& reason) {
  GyroAccelResult result;
  result.gravity_mps2 = wgs84_gravity_mps2(series.lat_deg, series.height_m);
  FlipFitter fitter(series, seg, opt);
  for (std::size_t i = 0; i < seg.outer_moves.size(); ++i) {
    const OuterMove& mv = seg.outer_moves[i];
    const double t = series.points[mv.first].time_s;
    if (std::abs(mv.angle_deg) < opt.min_angle_deg) {
      result.notes.push_back("outer move at t=" + std::to_string(t) +
                             " s skipped: " + std::to_string(mv.angle_deg) + " deg is not a flip");
      continue;
    }
    if (mv.inner_moved) {
      result.notes.push_back("flip at t=" + std::to_string(t) +
                             " s skipped: the inner axis moved during it");
      continue;
    }
    if (mv.hidden) {
      result.notes.push_back("flip at t=" + std::to_string(t) + " s skipped: no NAV for " +
                             std::to_string(mv.nav_gap_s) + " s during it (over a quarter of it)");
      continue;
    }
    FlipEvent flip;
    std::string note;
    if (fitter.fit(i, result.gravity_mps2, flip, note)) {
      result.flips.push_back(flip);
    } else {
      result.notes.push_back(note);
    }
  }
  if (result.flips.empty()) {
    reason = seg.outer_moves.empty() ? "no outer-axis motion in the capture"
                                     : "no outer flip with enough data before and after it";
    return std::nullopt;
  }
  fit_flips(result, opt);
  return result;
}

void fit_flips(GyroAccelResult& r, const GyroAccelOptions& opt) {
  const std::size_t n = r.flips.size();
  double max_kz = 0, max_kx = 0;
  for (const FlipEvent& f : r.flips) {
    max_kz = std::max(max_kz, std::abs(f.bias_coeff_z_s));
    max_kx = std::max(max_kx, std::abs(f.bias_coeff_x_s));
  }
  auto solve = [&](bool with_z, bool with_x) {
    const int p = 1 + (with_z ? 1 : 0) + (with_x ? 1 : 0);
    Eigen::MatrixXd nn = Eigen::MatrixXd::Zero(p, p);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(p);
    for (const FlipEvent& f : r.flips) {
      Eigen::VectorXd x(p);
      int j = 0;
      x(j++) = f.gain_mps_per_s;
      if (with_z) x(j++) = f.bias_coeff_z_s;
      if (with_x) x(j++) = f.bias_coeff_x_s;
      const double w = 1.0 / (f.stderr_mps * f.stderr_mps);
      nn += w * x * x.transpose();
      b += w * x * f.stair_mps;
    }
    return std::pair{solve_normal(nn, b), p};
  };
  // Separable only when the flips do not all carry the same ratio of bias to delay term.
  auto separable = [&](bool with_z, bool with_x) {
    const auto [sol, p] = solve(with_z, with_x);
    return sol.rank == p && static_cast<std::size_t>(p) <= n &&
           sol.covariance.diagonal().minCoeff() > 0;
  };
  bool with_z = n >= 2 && max_kz > 0 && separable(true, false);
  if (with_z) {
    // Reject near-collinearity: correlation of the delay and bias estimates.
    const auto [sol, p] = solve(true, false);
    const double corr =
        sol.covariance(0, 1) / std::sqrt(sol.covariance(0, 0) * sol.covariance(1, 1));
    if (std::abs(corr) > 0.999) with_z = false;
  }
  const bool with_x = with_z && n >= 3 && max_kx > 0.1 * max_kz && separable(true, true);
  if (!with_z) {
    r.notes.push_back(
        "accelerometer-bias term not separable (flips of one kind only): fitted with b = 0");
  }
  const auto [sol, p] = solve(with_z, with_x);
  r.bias_estimated = with_z;
  r.delay_s = sol.beta(0);
  r.stderr_s = std::sqrt(std::max(0.0, sol.covariance(0, 0)));
  r.accel_bias_mps2 = with_z ? sol.beta(1) : 0.0;
  r.accel_bias_stderr_mps2 = with_z ? std::sqrt(std::max(0.0, sol.covariance(1, 1))) : 0.0;
  r.accel_bias_x_mps2 = with_x ? sol.beta(2) : 0.0;
  double chi2 = 0;
  for (FlipEvent& f : r.flips) {
    f.delay_term_mps = f.gain_mps_per_s * r.delay_s;
    f.bias_term_mps = f.bias_coeff_z_s * r.accel_bias_mps2 + f.bias_coeff_x_s * r.accel_bias_x_mps2;
    f.normalized_residual = (f.stair_mps - f.delay_term_mps - f.bias_term_mps) / f.stderr_mps;
    chi2 += f.normalized_residual * f.normalized_residual;
  }
  r.chi2 = chi2;
  r.dof = static_cast<int>(n) - p;
  r.p_value = chi2_survival(chi2, r.dof);
  r.consistency_checked = r.dof >= 1;
  r.consistent = r.consistency_checked && r.p_value >= opt.min_p_value;
}

}  // namespace hilt::estimation
