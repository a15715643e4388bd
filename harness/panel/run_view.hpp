#pragma once
// A recorded run as the panel shows it (verdict, failing measurements with their limits, steps,
// who did what), from the database: the same record `hilt show` prints, so the panel and the CLI
// cannot disagree.
#include <nlohmann/json.hpp>

#include "db/records.hpp"

namespace hilt::panel {

// { id, phase: "finished", status, reason, unit, operator, procedure, procedure_version, station,
//   batch_uuid, socket, start_utc, end_utc, steps [{name, status, message}], failing [{step, name,
//   value, unit, low, high, expected}], counts {pass, fail, none}, report (URL or null),
//   events [...], batch [{id, socket, unit, status}] (empty: a run on its own) }
nlohmann::json run_view(const db::RunRecord& record);

// One history row: { id, start_utc, end_utc, unit, operator, procedure, procedure_version,
//   status, reason, pass, fail, none, report, batch_uuid, socket } (batch_uuid empty: a run on
//   its own).
nlohmann::json history_row(const db::RunSummary& run);

}  // namespace hilt::panel
