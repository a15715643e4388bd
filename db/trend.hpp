#pragma once
// Trends of one measurement over units in time order, as an individuals control chart (SPC):
// the mean, sigma estimated from the average moving range (MR-bar / 1.128, Shewhart's individuals
// chart, which a drift or a shift does not inflate the way the sample standard deviation is),
// control limits at mean +- 3 sigma, and the points outside them flagged. The same for a station's
// database (`hilt trend`) and the central server (`hilt trend --fleet`). See docs/fleet.md.
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "db/records.hpp"

namespace hilt::db {

struct TrendFilter {
  std::string measurement;                  // e.g. dt_ge_s
  std::optional<std::string> step{};        // the step's name, when it is measured in several
  std::optional<std::string> unit_model{};  // only units of this model
  std::optional<std::string> since_utc{};   // runs started at or after (normalize_utc form)
  std::optional<std::string> station{};     // fleet: station name or UUID
  std::optional<std::string> procedure{};   // only runs of this procedure (name)
};

struct TrendPoint {
  std::string time_utc{};    // the run's start (fleet: on the server's time scale, start_at)
  std::string run{};         // the run's UUID
  RunId station_run_id = 0;  // its number on its station
  std::string station{};
  std::string unit_serial{};
  std::string unit_model{};
  std::string step{};
  double value = 0;
  std::string unit{};
  std::optional<double> low{};
  std::optional<double> high{};
  Verdict verdict = Verdict::kNone;
  bool out_of_control = false;  // outside mean +- 3 sigma
};

// The moving-range constant d2 for ranges of two consecutive points.
inline constexpr double kMovingRangeD2 = 1.128;

struct Trend {
  TrendFilter filter{};
  std::string source{};  // "database FILE" or "fleet server URL"
  std::string step{};    // the step the points come from
  std::string unit{};
  std::vector<TrendPoint> points{};  // time order
  // Control chart; limits need at least two points (has_limits).
  bool has_limits = false;
  double mean = 0;
  double sigma = 0;   // MR-bar / d2
  double stddev = 0;  // sample standard deviation, for comparison
  double ucl = 0;     // mean + 3 sigma
  double lcl = 0;     // mean - 3 sigma
  std::size_t out_of_control = 0;
};

// Builds the chart from points in time order. A measurement taken in more than one step (dt_ge_s
// before and after compensation) needs filter.step: hilt::InputError listing the steps.
Trend make_trend(std::vector<TrendPoint> points, const TrendFilter& filter, std::string source);

// The summary (mean, sigma, limits) and the out-of-control points, for people.
void write_trend_text(std::ostream& out, const Trend& trend);
// Everything, every point included, for scripts.
void write_trend_json(std::ostream& out, const Trend& trend);

}  // namespace hilt::db
