#include "procedures/measurements.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace hilt::procedures {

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

void MeasuredSet::set_missing(std::initializer_list<MeasurementInfo> names,
                              const std::string& reason) {
  for (const MeasurementInfo& info : names) missing_by_name.emplace_back(info.name, reason);
}

void MeasuredSet::add(const MeasurementInfo& info, double value, std::optional<double> std_error) {
  values.push_back(
      {std::string(info.name), value, std::string(info.unit), std_error, info.is_bool});
}

void MeasuredSet::add_bool(const MeasurementInfo& info, bool value) {
  add(info, value ? 1.0 : 0.0);
}

void MeasuredSet::add_data(std::string name, double value, std::string unit,
                           std::optional<double> std_error) {
  values.push_back({std::move(name), value, std::move(unit), std_error, false});
}

Verdict judge_value(const Limit& limit, double value) noexcept {
  return judge(value, limit.low, limit.high, limit.expected, limit.marginal_low,
               limit.marginal_high);
}

Judged Judged::of(const Measured& m) {
  Judged j;
  j.measurement.name = m.name;
  j.measurement.value = m.value;
  j.measurement.unit = m.unit;
  j.measurement.std_error = m.std_error;
  j.is_bool = m.is_bool;
  return j;
}

namespace {

void set_limits(Measurement& m, const Limit& limit) {
  m.low = limit.low;
  m.high = limit.high;
  m.expected = limit.expected;
  m.marginal_low = limit.marginal_low;
  m.marginal_high = limit.marginal_high;
}

Judged judge_one(const MeasuredSet& set, const Limit& limit) {
  if (const Measured* m = set.find(limit.name)) {
    Judged j = Judged::of(*m);
    set_limits(j.measurement, limit);
    j.measurement.verdict = judge_value(limit, m->value);
    return j;
  }
  const MeasurementInfo* info = find_limitable_measurement(limit.name);
  Judged j = Judged::of({limit.name, std::nan(""), info ? std::string(info->unit) : "",
                         std::nullopt, info && info->is_bool});
  set_limits(j.measurement, limit);
  j.measurement.verdict = Verdict::kFail;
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
    // Passes when one alternative passes; marginal when the only passing ones are marginal.
    bool any_pass = false, any_marginal = false;
    std::string detail;
    for (const Limit& alternative : limit.any_of) {
      const Judged alt = judge_one(set, alternative);
      any_pass = any_pass || alt.measurement.verdict == Verdict::kPass;
      any_marginal = any_marginal || alt.measurement.verdict == Verdict::kMarginal;
      if (!detail.empty()) detail += " or ";
      detail += alternative.name + " " + std::string(to_string(alt.measurement.verdict));
    }
    Judged j =
        Judged::of({limit.name, any_pass || any_marginal ? 1.0 : 0.0, "", std::nullopt, true});
    j.measurement.expected = true;
    j.measurement.verdict = any_pass       ? Verdict::kPass
                            : any_marginal ? Verdict::kMarginal
                                           : Verdict::kFail;
    j.note = "any of: " + detail;
    out.push_back(std::move(j));
    limited.insert(limit.name);
  }
  for (const Measured& m : set.values) {
    if (limited.count(m.name)) continue;
    out.push_back(Judged::of(m));
  }
  return out;
}

Verdict overall(const std::vector<Judged>& judged) noexcept {
  bool any_pass = false;
  for (const Judged& j : judged) {
    if (j.measurement.verdict == Verdict::kFail) return Verdict::kFail;
    any_pass = any_pass || passes(j.measurement.verdict);
  }
  return any_pass ? Verdict::kPass : Verdict::kNone;
}

}  // namespace hilt::procedures
