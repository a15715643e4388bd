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

#include "db/control_rules.hpp"
#include "db/records.hpp"

namespace hilt::db {

struct TrendFilter {
  std::string measurement;                  // e.g. dt_ge_s
  std::optional<std::string> step{};        // the step's name, when it is measured in several
  std::optional<std::string> unit_model{};  // only units of this model
  std::optional<std::string> since_utc{};   // runs started at or after (normalize_utc form)
  std::optional<std::string> station{};     // fleet: station name or UUID
  std::optional<std::string> procedure{};   // only runs of this procedure (name)
  std::optional<std::string> socket{};      // only the units of this socket of batches
  bool with_sockets = false;                // fleet: fill TrendPoint::socket (a lookup more)
};

struct TrendPoint {
  std::string time_utc{};    // the run's start (fleet: on the server's time scale, start_at)
  std::string run{};         // the run's UUID
  RunId station_run_id = 0;  // its number on its station
  std::string station{};
  std::string unit_serial{};
  std::string unit_model{};
  std::string step{};
  std::string socket{};  // its unit's socket in a batch ("" for a run on its own)
  double value = 0;
  std::string unit{};
  std::optional<double> low{};
  std::optional<double> high{};
  Verdict verdict = Verdict::kNone;
  bool out_of_control = false;       // outside mean +- 3 sigma
  std::vector<std::string> rules{};  // the control-chart rules whose violations involve it
};

// Where the control limits come from and what is judged (docs/fleet.md, "Control-chart rules").
struct ChartOptions {
  std::optional<std::size_t> baseline_points{};  // the first N points (of those since the date)
  std::optional<std::string> baseline_since{};   // points at or after (normalize_utc form)
  RuleSet rules = RuleSet::kNone;
  bool capability = false;
};

struct Trend {
  TrendFilter filter{};
  std::string source{};  // "database FILE" or "fleet server URL"
  std::string step{};    // the step the points come from
  std::string unit{};
  std::vector<TrendPoint> points{};  // time order
  // The baseline the limits come from: points[baseline_first, baseline_last) (all by default).
  ChartOptions chart{};
  std::size_t baseline_first = 0;
  std::size_t baseline_last = 0;
  std::vector<Violation> violations{};  // of chart.rules; point indices into `points`
  std::optional<Capability> capability{};
  // The measurement's limits capability is judged against (those of the newest point).
  std::optional<double> capability_low{}, capability_high{};
  // Control chart; limits need at least two points (has_limits).
  bool has_limits = false;
  double mean = 0;
  double sigma = 0;   // MR-bar / d2
  double stddev = 0;  // sample standard deviation, for comparison
  double ucl = 0;     // mean + 3 sigma
  double lcl = 0;     // mean - 3 sigma
  std::size_t out_of_control = 0;
};

// Builds the chart from points in time order: the limits from the baseline, every point judged
// against them, the rules applied to the points before the baseline, the baseline and the points
// after it apart (no window spans two of them). A measurement taken in more than one step
// (dt_ge_s before and after compensation) needs filter.step: hilt::InputError listing the steps;
// a baseline of fewer than two points is hilt::InputError too.
Trend make_trend(std::vector<TrendPoint> points, const TrendFilter& filter, std::string source,
                 const ChartOptions& chart = {});

}  // namespace hilt::db
