#include "db/trend.hpp"

#include <cmath>
#include <map>

#include "core/error.hpp"

namespace hilt::db {

Trend make_trend(std::vector<TrendPoint> points, const TrendFilter& filter, std::string source) {
  Trend trend;
  trend.filter = filter;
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
  if (n < 2) return trend;
  double sum = 0;
  double moving_range_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += trend.points[i].value;
    if (i > 0) moving_range_sum += std::abs(trend.points[i].value - trend.points[i - 1].value);
  }
  trend.mean = sum / static_cast<double>(n);
  double squares = 0;
  for (const TrendPoint& p : trend.points)
    squares += (p.value - trend.mean) * (p.value - trend.mean);
  trend.stddev = std::sqrt(squares / static_cast<double>(n - 1));
  trend.sigma = moving_range_sum / static_cast<double>(n - 1) / kMovingRangeD2;
  trend.ucl = trend.mean + 3 * trend.sigma;
  trend.lcl = trend.mean - 3 * trend.sigma;
  trend.has_limits = true;
  for (TrendPoint& p : trend.points) {
    p.out_of_control = p.value > trend.ucl || p.value < trend.lcl;
    trend.out_of_control += p.out_of_control;
  }
  return trend;
}

}  // namespace hilt::db
