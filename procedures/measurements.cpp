#include "procedures/measurements.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace hilt::procedures {

std::string_view to_string(Verdict verdict) noexcept {
  switch (verdict) {
    case Verdict::kPass:
      return "pass";
    case Verdict::kFail:
      return "fail";
    case Verdict::kNone:
      return "none";
  }
  return "none";
}

const Measured* MeasuredSet::find(std::string_view name) const noexcept {
  for (const Measured& m : values)
    if (m.name == name) return &m;
  return nullptr;
}

std::string MeasuredSet::why_missing(std::string_view name) const {
  for (const auto& [n, reason] : missing_by_name)
    if (n == name) return reason;
  std::string all;
  for (const std::string& reason : missing_reasons) all += (all.empty() ? "" : "; ") + reason;
  return all;
}

void MeasuredSet::set_missing(std::initializer_list<const char*> names, const std::string& reason) {
  for (const char* name : names) missing_by_name.emplace_back(name, reason);
}

void MeasuredSet::add(std::string name, double value, std::string unit,
                      std::optional<double> std_error) {
  values.push_back({std::move(name), value, std::move(unit), std_error, false});
}

void MeasuredSet::add_bool(std::string name, bool value) {
  values.push_back({std::move(name), value ? 1.0 : 0.0, "", std::nullopt, true});
}

const std::vector<MeasurementInfo>& analysis_measurements() {
  static const std::vector<MeasurementInfo> kInfo = {
      {"nav_frames", "", false, "valid NAV frames in the capture"},
      {"frame_loss_pct", "%", false, "NAV frames missing from the counter sequence, percent"},
      {"crc_error_pct", "%", false, "CRC errors per candidate frame, percent"},
      {"counter_gaps", "", false, "places where the NAV counter jumps"},
      {"dt_ge_s", "s", false, "gyro-encoder asynchrony (positive: the encoder leads)"},
      {"dt_ge_abs_s", "s", false, "|dt_ge|"},
      {"hysteresis_deg", "deg", false, "encoder hysteresis h, the intercept of the stair fit"},
      {"hysteresis_abs_deg", "deg", false, "|h|"},
      {"hysteresis_significant", "", true, "h differs from zero beyond its error"},
      {"r_squared", "", false, "R^2 of the stair-against-rate fit"},
      {"linear", "", true, "the stairs agree with 2*w*dt_ge + h within their errors"},
      {"rates", "", false, "inner rates with a usable stair"},
      {"dt_ga_s", "s", false, "gyro-accelerometer asynchrony (positive: the accelerometer lags)"},
      {"dt_ga_abs_s", "s", false, "|dt_ga|"},
      {"flips", "", false, "outer flips used"},
      {"flips_consistent", "", true, "the flips agree with the model within their errors"},
      {"heading_error_deg", "deg", false, "unit heading minus requested (attitude step)"},
      {"pitch_error_deg", "deg", false, "unit pitch minus requested (attitude step)"},
      {"roll_error_deg", "deg", false, "unit roll minus requested (attitude step)"},
  };
  return kInfo;
}

const MeasurementInfo* find_analysis_measurement(std::string_view name) noexcept {
  for (const MeasurementInfo& info : analysis_measurements())
    if (info.name == name) return &info;
  return nullptr;
}

Verdict judge_value(const Limit& limit, double value) noexcept {
  if (limit.expected) return ((value != 0) == *limit.expected) ? Verdict::kPass : Verdict::kFail;
  if (!limit.low && !limit.high) return Verdict::kNone;
  if (std::isnan(value)) return Verdict::kFail;
  if (limit.low && value < *limit.low) return Verdict::kFail;
  if (limit.high && value > *limit.high) return Verdict::kFail;
  return Verdict::kPass;
}

namespace {

Judged judge_one(const MeasuredSet& set, const Limit& limit) {
  Judged j;
  j.low = limit.low;
  j.high = limit.high;
  j.expected = limit.expected;
  if (const Measured* m = set.find(limit.name)) {
    j.measured = *m;
    j.verdict = judge_value(limit, m->value);
    return j;
  }
  const MeasurementInfo* info = find_analysis_measurement(limit.name);
  j.measured = {limit.name, std::nan(""), info ? std::string(info->unit) : "", std::nullopt,
                info && info->is_bool};
  j.verdict = Verdict::kFail;
  j.note = "not measured";
  const std::string why = set.why_missing(limit.name);
  if (!why.empty()) j.note += ": " + why;
  return j;
}

}  // namespace

std::vector<Judged> judge_all(const MeasuredSet& set, const std::vector<Limit>& limits) {
  std::vector<Judged> out;
  std::set<std::string> limited;
  for (const Limit& limit : limits) {
    if (limit.any_of.empty()) {
      out.push_back(judge_one(set, limit));
      limited.insert(limit.name);
      continue;
    }
    bool any_pass = false;
    std::string detail;
    for (const Limit& alternative : limit.any_of) {
      const Judged alt = judge_one(set, alternative);
      any_pass = any_pass || alt.verdict == Verdict::kPass;
      if (!detail.empty()) detail += " or ";
      detail += alternative.name + " " + std::string(to_string(alt.verdict));
    }
    Judged j;
    j.measured = {limit.name, any_pass ? 1.0 : 0.0, "", std::nullopt, true};
    j.expected = true;
    j.verdict = any_pass ? Verdict::kPass : Verdict::kFail;
    j.note = "any of: " + detail;
    out.push_back(std::move(j));
    limited.insert(limit.name);
  }
  for (const Measured& m : set.values) {
    if (limited.count(m.name)) continue;
    Judged j;
    j.measured = m;
    out.push_back(std::move(j));
  }
  return out;
}

Verdict overall(const std::vector<Judged>& judged) noexcept {
  bool any_pass = false;
  for (const Judged& j : judged) {
    if (j.verdict == Verdict::kFail) return Verdict::kFail;
    any_pass = any_pass || j.verdict == Verdict::kPass;
  }
  return any_pass ? Verdict::kPass : Verdict::kNone;
}

}  // namespace hilt::procedures
