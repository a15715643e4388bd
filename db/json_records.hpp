#pragma once
// The JSON form of the records, shared by the formats of hilt::db and hilt::fleet (internal: the
// users of this header link nlohmann_json themselves). Absent and NaN numbers are null.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "db/records.hpp"

namespace hilt::db {

nlohmann::json optional_number(const std::optional<double>& value);
nlohmann::json number_or_null(double value);
nlohmann::json text_or_null(const std::string& text);  // "" (not set: a time, a batch) is null
nlohmann::json to_json(const RunSummary& run);
// The one JSON form of each record: `hilt show --json` and the panel's /api/runs/ID print
// to_json(RunRecord); the fleet upload sends the measurements, steps and artifacts in these forms
// (with the run's UUID added), so a key means the same wherever it appears.
nlohmann::json to_json(const Measurement& measurement);
nlohmann::json to_json(const MeasurementRecord& record);  // + id, recorded_utc
nlohmann::json to_json(const StepRecord& step);           // without its measurements
nlohmann::json to_json(const ArtifactRecord& artifact);
nlohmann::json to_json(const RunEventRecord& event);
nlohmann::json to_json(const RunRecord& run);  // the summary, traceability, steps with their
                                               // measurements, artifacts and events
// Strict UTF-8 would throw on invalid bytes: they become U+FFFD instead (the database keeps the
// bytes). indent -1: one line.
std::string dump_json(const nlohmann::json& j, int indent);

}  // namespace hilt::db
