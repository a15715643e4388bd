#include "harness/panel/run_view.hpp"

#include <cmath>

namespace hilt::panel {

namespace {

using nlohmann::json;

json optional_number(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json(*v) : json(nullptr);
}

std::string report_url(db::RunId run) { return "/runs/" + std::to_string(run) + "/report"; }

}  // namespace

json run_view(const db::RunRecord& record) {
  const db::RunSummary& s = record.summary;
  json v = {{"id", s.id},
            {"phase", s.status == hilt::RunStatus::kRunning ? "running" : "finished"},
            {"status", hilt::to_string(s.status)},
            {"reason", s.reason},
            {"unit", s.unit_serial},
            {"operator", s.operator_name},
            {"procedure", s.procedure_name},
            {"procedure_version", s.procedure_version},
            {"station", s.station_name},
            {"batch_uuid", s.batch_uuid},
            {"socket", s.socket},
            {"start_utc", s.start_utc},
            {"end_utc", s.end_utc},
            {"counts",
             {{"pass", s.pass_count},
              {"fail", s.fail_count},
              {"none", s.none_count},
              {"marginal", s.marginal_count}}}};
  json steps = json::array(), failing = json::array(), marginal = json::array();
  for (const db::StepRecord& step : record.steps) {
    steps.push_back(
        {{"name", step.name}, {"status", hilt::to_string(step.status)}, {"message", step.message}});
    for (const db::MeasurementRecord& m : step.measurements) {
      if (m.measurement.verdict == hilt::Verdict::kMarginal)
        marginal.push_back({{"step", step.name}, {"name", m.measurement.name}});
      if (m.measurement.verdict != hilt::Verdict::kFail) continue;
      const hilt::Measurement& x = m.measurement;
      failing.push_back({{"step", step.name},
                         {"name", x.name},
                         {"value", optional_number(x.value)},
                         {"unit", x.unit},
                         {"low", optional_number(x.low)},
                         {"high", optional_number(x.high)},
                         {"expected", x.expected ? json(*x.expected) : json(nullptr)}});
    }
  }
  v["steps"] = std::move(steps);
  v["failing"] = std::move(failing);
  v["marginal"] = std::move(marginal);
  bool has_report = false;
  for (const db::ArtifactRecord& a : record.artifacts) has_report |= a.artifact.kind == "report";
  v["report"] = has_report ? json(report_url(s.id)) : json(nullptr);
  json events = json::array();
  for (const db::RunEventRecord& e : record.events)
    events.push_back({{"kind", e.event.kind},
                      {"actor", e.event.actor},
                      {"client", e.event.client},
                      {"detail", e.event.detail},
                      {"utc", e.recorded_utc}});
  v["events"] = std::move(events);
  json batch = json::array();  // the runs of its batch, itself too, by socket
  for (const db::RunSummary& run : record.batch)
    batch.push_back({{"id", run.id},
                     {"socket", run.socket},
                     {"unit", run.unit_serial},
                     {"status", hilt::to_string(run.status)}});
  v["batch"] = std::move(batch);
  return v;
}

json history_row(const db::RunSummary& s) {
  return {{"id", s.id},
          {"start_utc", s.start_utc},
          {"end_utc", s.end_utc},
          {"unit", s.unit_serial},
          {"operator", s.operator_name},
          {"procedure", s.procedure_name},
          {"procedure_version", s.procedure_version},
          {"status", hilt::to_string(s.status)},
          {"reason", s.reason},
          {"pass", s.pass_count},
          {"fail", s.fail_count},
          {"none", s.none_count},
          {"report", report_url(s.id)},
          {"batch_uuid", s.batch_uuid},
          {"socket", s.socket}};
}

}  // namespace hilt::panel
