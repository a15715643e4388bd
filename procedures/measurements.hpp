#pragma once
// Measurements a step produces and their verdicts against the procedure's limits. Every limit's
// verdict is recorded; a run passes only when every limit passes.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/measurement.hpp"
#include "core/verdict.hpp"
#include "procedures/measurement_names.hpp"
#include "procedures/procedure.hpp"

namespace hilt::procedures {

struct Measured {
  std::string name;
  double value = 0;
  std::string unit;  // "s", "deg", "%", "" (booleans and counts)
  std::optional<double> std_error;
  bool is_bool = false;
};

// A measurement judged against its limit (or recorded as data, kNone): the record itself
// (core/measurement.hpp), as the database, the reports and the fleet keep it.
struct Judged {
  Measurement measurement;
  bool is_bool = false;  // shown as true/false
  std::string note;      // why a limit failed without a value ("not measured: ...")

  // The value of `m`, not yet judged: no limits, Verdict::kNone.
  static Judged of(const Measured& m);
};

// What an analysis (or an attitude check) produced; `missing` explains absent measurements
// (e.g. "gyro_accel: no outer flips in the capture").
struct MeasuredSet {
  std::vector<Measured> values;
  std::vector<std::string> missing_reasons;  // for any measurement that is absent
  std::vector<std::pair<std::string, std::string>> missing_by_name;  // name, why it is absent

  // Why `name` is absent: its own reason if one was given, else all the general ones.
  std::string why_missing(std::string_view name) const;
  void set_missing(std::initializer_list<MeasurementInfo> names, const std::string& reason);

  const Measured* find(std::string_view name) const noexcept;
  // A measurement of the table (measurement_names.hpp), in its unit.
  void add(const MeasurementInfo& info, double value,
           std::optional<double> std_error = std::nullopt);
  void add_bool(const MeasurementInfo& info, bool value);
  // Data named outside the table (the per-rate stairs: stair_at_rate_name).
  void add_data(std::string name, double value, std::string unit,
                std::optional<double> std_error = std::nullopt);
};

// Verdict of one value against one limit (hilt::judge: NaN fails any limit).
Verdict judge_value(const Limit& limit, double value) noexcept;

// Judges `set` against `limits`: every limited measurement gets its verdict (a limit on a missing
// measurement fails, with a note), an any_of limit adds a boolean measurement; the remaining
// measurements are recorded as data (kNone). Order: limits first, in file order, then the data.
std::vector<Judged> judge_all(const MeasuredSet& set, const std::vector<Limit>& limits);

// kFail if any judged item failed, else kPass if any passed (or was marginal), else kNone.
Verdict overall(const std::vector<Judged>& judged) noexcept;

}  // namespace hilt::procedures
