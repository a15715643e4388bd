#include "db/trend.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "core/error.hpp"

namespace hilt::db {

namespace {

// [first, last) of the baseline in time-ordered points.
std::pair<std::size_t, std::size_t> baseline_range(const std::vector<TrendPoint>& points,
                                                   const ChartOptions& chart) {
  std::size_t first = 0;
  if (chart.baseline_since)
    while (first < points.size() && points[first].time_utc < *chart.baseline_since) ++first;
  std::size_t last = points.size();
  if (chart.baseline_points) last = std::min(last, first + *chart.baseline_points);
  return {first, last};
}

void apply_rules(Trend& trend) {
  std::vector<double> values;
  values.reserve(trend.points.size());
  for (const TrendPoint& p : trend.points) values.push_back(p.value);
  const std::size_t n = values.size();
  for (const auto& [first, last] :
       {std::pair{std::size_t{0}, trend.baseline_first},
        std::pair{trend.baseline_first, trend.baseline_last}, std::pair{trend.baseline_last, n}}) {
    std::vector<Violation> found =
        find_violations(values, first, last, trend.mean, trend.sigma, trend.chart.rules);
    trend.violations.insert(trend.violations.end(), found.begin(), found.end());
  }
  std::stable_sort(trend.violations.begin(), trend.violations.end(),
                   [](const Violation& a, const Violation& b) { return a.signal < b.signal; });
  for (const Violation& v : trend.violations)
    for (const std::size_t i : v.points) {
      std::vector<std::string>& rules = trend.points[i].rules;
      if (std::find(rules.begin(), rules.end(), v.rule) == rules.end()) rules.push_back(v.rule);
    }
}

}  // namespace

Trend make_trend(std::vector<TrendPoint> points, const TrendFilter& filter, std::string source,
                 const ChartOptions& chart) {
  Trend trend;
  trend.filter = filter;
  trend.chart = chart;
  trend.source = std::move(source);
  std::map<std::string, std::size_t> steps;
  for (const TrendPoint& p : points) ++steps[p.step];
  if (steps.size() > 1) {
    std::string list;
    for (const auto& [name, count] : steps)
      list += (list.empty() ? "'" : ", '") + name + "' (" + std::to_string(count) + ")";
    throw InputError("measurement '" + filter.measurement + "' is taken in " +
                     std::to_string(steps.size()) + " steps: " + list +
                     "; choose one with --step NAME");
  }
  if (!steps.empty()) trend.step = steps.begin()->first;
  if (!points.empty()) trend.unit = points.front().unit;
  trend.points = std::move(points);

  const std::size_t n = trend.points.size();
  std::tie(trend.baseline_first, trend.baseline_last) = baseline_range(trend.points, chart);
  const bool chosen = chart.baseline_points || chart.baseline_since;
  if (n > 0 && chosen && trend.baseline_last - trend.baseline_first < 2)
    throw InputError("the baseline has " +
                     std::to_string(trend.baseline_last - trend.baseline_first) + " of the " +
                     std::to_string(n) +
                     " values: control limits need at least two (--baseline N, --baseline-since)");
  if (n < 2) return trend;
  std::vector<double> baseline;
  for (std::size_t i = trend.baseline_first; i < trend.baseline_last; ++i)
    baseline.push_back(trend.points[i].value);
  trend.mean = mean_of(baseline);
  trend.stddev = sample_stddev(baseline);
  trend.sigma = moving_range_sigma(baseline);
  trend.ucl = trend.mean + 3 * trend.sigma;
  trend.lcl = trend.mean - 3 * trend.sigma;
  trend.has_limits = true;
  for (TrendPoint& p : trend.points) {
    p.out_of_control = p.value > trend.ucl || p.value < trend.lcl;
    trend.out_of_control += p.out_of_control;
  }
  apply_rules(trend);
  if (chart.capability) {
    trend.capability_low = trend.points.back().low;
    trend.capability_high = trend.points.back().high;
    trend.capability = db::capability(baseline, trend.capability_low, trend.capability_high);
  }
  return trend;
}

}  // namespace hilt::db
