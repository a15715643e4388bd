#include "db/json_records.hpp"

#include <cmath>

namespace hilt::db {

using nlohmann::json;

json optional_number(const std::optional<double>& value) {
  if (!value || !std::isfinite(*value)) return nullptr;
  return *value;
}

json number_or_null(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

json text_or_null(const std::string& text) { return text.empty() ? json(nullptr) : json(text); }

json to_json(const RunSummary& r) {
  return json{{"id", r.id},
              {"start_utc", r.start_utc},
              {"end_utc", text_or_null(r.end_utc)},
              {"unit", r.unit_serial},
              {"unit_model", r.unit_model},
              {"station", r.station_name},
              {"procedure", r.procedure_name},
              {"procedure_version", r.procedure_version},
              {"operator", r.operator_name},
              {"status", to_string(r.status)},
              {"reason", r.reason},
              {"marginal", r.marginal()},
              {"verdicts",
               {{"pass", r.pass_count},
                {"fail", r.fail_count},
                {"none", r.none_count},
                {"marginal", r.marginal_count}}},
              {"batch_uuid", text_or_null(r.batch_uuid)},
              {"socket", r.socket}};
}

json to_json(const Measurement& m) {
  return json{{"name", m.name},
              {"value", number_or_null(m.value)},
              {"unit", m.unit},
              {"low", optional_number(m.low)},
              {"high", optional_number(m.high)},
              {"expected", m.expected ? json(*m.expected) : json(nullptr)},
              {"std_error", optional_number(m.std_error)},
              {"marginal_low", optional_number(m.marginal_low)},
              {"marginal_high", optional_number(m.marginal_high)},
              {"verdict", to_string(m.verdict)}};
}

json to_json(const MeasurementRecord& record) {
  json m = to_json(record.measurement);
  m["id"] = record.id;
  m["recorded_utc"] = record.recorded_utc;
  return m;
}

json to_json(const StepRecord& step) {
  return json{{"id", step.id},
              {"index", step.index},
              {"name", step.name},
              {"start_utc", step.start_utc},
              {"end_utc", text_or_null(step.end_utc)},
              {"status", to_string(step.status)},
              {"message", step.message}};
}

json to_json(const ArtifactRecord& a) {
  return json{{"id", a.id},
              {"kind", a.artifact.kind},
              {"path", a.artifact.path},
              {"size_bytes", a.artifact.size_bytes},
              {"sha256", a.artifact.sha256},
              {"complete", a.artifact.complete},
              {"recorded_utc", a.recorded_utc}};
}

json to_json(const RunEventRecord& e) {
  return json{{"id", e.id},
              {"kind", e.event.kind},
              {"actor", e.event.actor},
              {"client", e.event.client},
              {"detail", e.event.detail},
              {"recorded_utc", e.recorded_utc}};
}

json to_json(const RunRecord& run) {
  json j = to_json(run.summary);
  j["software_version"] = run.software_version;
  j["git_hash"] = run.git_hash;
  j["host"] = run.host;
  j["pid"] = run.pid;
  j["station_description"] = run.station_description;
  j["station_config_sha256"] = run.station_config_sha256;
  j["procedure_sha256"] = run.procedure_sha256;
  j["uuid"] = run.uuid;
  j["fleet_synced_utc"] = text_or_null(run.fleet_synced_utc);
  json steps = json::array();
  for (const StepRecord& step : run.steps) {
    json s = to_json(step);
    json measurements = json::array();
    for (const MeasurementRecord& record : step.measurements)
      measurements.push_back(to_json(record));
    s["measurements"] = std::move(measurements);
    steps.push_back(std::move(s));
  }
  j["steps"] = std::move(steps);
  json artifacts = json::array();
  for (const ArtifactRecord& a : run.artifacts) artifacts.push_back(to_json(a));
  j["artifacts"] = std::move(artifacts);
  json events = json::array();
  for (const RunEventRecord& e : run.events) events.push_back(to_json(e));
  j["events"] = std::move(events);
  json batch = json::array();
  for (const RunSummary& r : run.batch)
    batch.push_back({{"id", r.id},
                     {"socket", r.socket},
                     {"unit", r.unit_serial},
                     {"status", to_string(r.status)},
                     {"marginal", r.marginal()}});
  j["batch"] = std::move(batch);
  return j;
}

std::string dump_json(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace hilt::db
