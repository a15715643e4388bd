#include "estimation/rate_linearity.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "estimation/gyro_encoder.hpp"
#include "estimation/least_squares.hpp"

namespace hilt::estimation {
namespace {

using Events = std::vector<InnerEvent*>;

double weight(const InnerEvent& e) { return 1.0 / (e.stair_stderr_deg * e.stair_stderr_deg); }

// The events that can carry a weight, in time order.
Events weighted_events(GyroEncoderResult& r) {
  Events ev;
  for (InnerEvent& e : r.events) {
    if (e.stair_stderr_deg > 0 && std::isfinite(e.stair_stderr_deg) && e.rate_dps > 0) {
      ev.push_back(&e);
    }
  }
  return ev;
}

// By increasing rate; a new cluster starts above (1 + tolerance) times the first rate of the last.
std::vector<Events> cluster_by_rate(const Events& ev, double tolerance) {
  Events by_rate = ev;
  std::sort(by_rate.begin(), by_rate.end(),
            [](const InnerEvent* a, const InnerEvent* b) { return a->rate_dps < b->rate_dps; });
  std::vector<Events> clusters;
  for (InnerEvent* e : by_rate) {
    if (clusters.empty() || e->rate_dps > clusters.back().front()->rate_dps * (1 + tolerance)) {
      clusters.emplace_back();
    }
    clusters.back().push_back(e);
  }
  return clusters;
}

// Weighted fit over the events: stair_i = 2 w_i dt + c_i h (dt alone without h).
NormalSolution fit_line(const Events& ev, bool with_h) {
  const int p = with_h ? 2 : 1;
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(p);
  for (const InnerEvent* e : ev) {
    const double w = weight(*e);
    Eigen::Vector2d x(2 * e->rate_dps, e->hysteresis_coeff);
    n += w * x.head(p) * x.head(p).transpose();
    b += w * x.head(p) * e->stair_deg;
  }
  return solve_normal(n, b);
}

// The line's parameters into the result; h is 0 (not estimated) when the fit could not separate it.
void set_line(GyroEncoderResult& r, const NormalSolution& sol, const GyroEncoderOptions& opt) {
  r.delay_s = sol.beta(0);
  r.stderr_s = std::sqrt(std::max(0.0, sol.covariance(0, 0)));
  r.hysteresis_deg = r.hysteresis_estimated ? sol.beta(1) : 0.0;
  r.hysteresis_stderr_deg =
      r.hysteresis_estimated ? std::sqrt(std::max(0.0, sol.covariance(1, 1))) : 0.0;
  r.hysteresis_significant =
      r.hysteresis_estimated &&
      std::abs(r.hysteresis_deg) > opt.significance_sigma * r.hysteresis_stderr_deg;
}

// The stair the line predicts at `rate` for hysteresis coefficient c.
double predicted(const GyroEncoderResult& r, double rate, double c) {
  return 2 * rate * r.delay_s + c * r.hysteresis_deg;
}

// Weighted sums of the events of one rate that share a hysteresis coefficient c.
struct CoefficientGroup {
  double c = 0;
  double sum_w = 0, sum_wy = 0;
};

// The chi^2 of the groups (rate, c) about the line, summed over the rates in order.
struct GroupChi2 {
  double chi2 = 0;
  int groups = 0;
};

void add_to_group(std::vector<CoefficientGroup>& groups, const InnerEvent& e, double w) {
  auto it = std::find_if(groups.begin(), groups.end(), [&](const CoefficientGroup& g) {
    return std::abs(g.c - e.hysteresis_coeff) < 1e-6;
  });
  if (it == groups.end()) {
    groups.push_back({e.hysteresis_coeff, 0.0, 0.0});
    it = groups.end() - 1;
  }
  it->sum_w += w;
  it->sum_wy += w * e.stair_deg;
}

// One rate: the weighted mean stair of its turn-rounds (else of its starts and stops with h added
// back), the line's value there, and its groups' contribution to the chi^2.
RateStair rate_stair(const Events& cluster, const GyroEncoderResult& r, GroupChi2& chi2) {
  RateStair rs;
  double rate_sum = 0;
  double wt = 0, wy = 0, wh = 0, why = 0;
  std::vector<CoefficientGroup> by_c;
  for (const InnerEvent* e : cluster) {
    rate_sum += e->rate_dps;
    const double w = weight(*e);
    if (std::abs(e->hysteresis_coeff - 1.0) < 1e-6) {
      wt += w;
      wy += w * e->stair_deg;
      ++rs.turnrounds;
    } else {
      wh += w;
      why += w * (e->stair_deg - e->hysteresis_coeff * r.hysteresis_deg);
      ++rs.starts_stops;
    }
    add_to_group(by_c, *e, w);
  }
  rs.rate_dps = rate_sum / static_cast<double>(cluster.size());
  rs.fitted_deg = predicted(r, rs.rate_dps, 1.0);
  if (wh > 0) {
    rs.half_stair_deg = why / wh;
    rs.half_stair_stderr_deg = 1.0 / std::sqrt(wh);
  }
  if (wt > 0) {
    rs.stair_deg = wy / wt;
    rs.stderr_deg = 1.0 / std::sqrt(wt);
  } else {
    rs.stair_deg = rs.half_stair_deg + r.hysteresis_deg;
    rs.stderr_deg = rs.half_stair_stderr_deg;
  }
  rs.normalized_residual = (rs.stair_deg - rs.fitted_deg) / rs.stderr_deg;
  for (const CoefficientGroup& g : by_c) {
    const double mean = g.sum_wy / g.sum_w;
    const double res = (mean - predicted(r, rs.rate_dps, g.c)) * std::sqrt(g.sum_w);
    chi2.chi2 += res * res;
    ++chi2.groups;
  }
  return rs;
}

// Weighted R^2 of the per-rate stairs about the line; none with fewer than two rates.
std::optional<double> weighted_r_squared(const std::vector<RateStair>& rates) {
  if (rates.size() < 2) return std::nullopt;
  double sw = 0, swy = 0;
  for (const RateStair& rs : rates) {
    const double w = 1.0 / (rs.stderr_deg * rs.stderr_deg);
    sw += w;
    swy += w * rs.stair_deg;
  }
  const double mean = swy / sw;
  double ss_res = 0, ss_tot = 0;
  for (const RateStair& rs : rates) {
    const double w = 1.0 / (rs.stderr_deg * rs.stderr_deg);
    ss_res += w * std::pow(rs.stair_deg - rs.fitted_deg, 2);
    ss_tot += w * std::pow(rs.stair_deg - mean, 2);
  }
  if (ss_tot > 0) return 1.0 - ss_res / ss_tot;
  return std::nullopt;
}

}  // namespace

void fit_across_rates(GyroEncoderResult& r, const GyroEncoderOptions& opt) {
  const Events ev = weighted_events(r);
  if (ev.empty()) return;
  const std::vector<Events> clusters = cluster_by_rate(ev, opt.rate_cluster_tolerance);

  NormalSolution sol = fit_line(ev, true);
  r.hysteresis_estimated = sol.rank == 2;
  if (!r.hysteresis_estimated) {
    sol = fit_line(ev, false);
    r.notes.push_back("hysteresis not separable (one rate, no starts or stops): fitted with h = 0");
  }
  set_line(r, sol, opt);
  for (InnerEvent* e : ev) {
    e->normalized_residual =
        (e->stair_deg - predicted(r, e->rate_dps, e->hysteresis_coeff)) / e->stair_stderr_deg;
  }

  r.rates.clear();
  GroupChi2 chi2;
  for (const Events& cluster : clusters) r.rates.push_back(rate_stair(cluster, r, chi2));
  r.chi2 = chi2.chi2;
  r.dof = chi2.groups - sol.rank;
  r.p_value = chi2_survival(chi2.chi2, r.dof);
  r.linearity_checked = r.rates.size() >= 2 && r.dof >= 1;
  r.linear = r.linearity_checked && r.p_value >= opt.min_p_value;
  r.r_squared = weighted_r_squared(r.rates);
}

}  // namespace hilt::estimation
