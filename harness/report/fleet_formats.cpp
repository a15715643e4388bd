#include "harness/report/fleet_formats.hpp"

#include "db/json_records.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::report {

using namespace hilt::db;  // the records these formats show
using namespace hilt::fleet;

void write_fleet_history(std::ostream& out, bool as_json,
                         const std::vector<FleetRunSummary>& runs) {
  if (as_json) {
    out << "[";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const FleetRunSummary& r = runs[i];
      nlohmann::json j = db::to_json(r.summary);
      j["uuid"] = r.uuid;
      j["station_uuid"] = r.station_uuid;
      j["start_at"] = r.start_at;
      j["received_at"] = r.received_at;
      j["clock_offset_s"] = r.clock_offset_s;
      out << (i == 0 ? "\n" : ",\n") << db::dump_json(j, -1);
    }
    out << (runs.empty() ? "]\n" : "\n]\n");
    return;
  }
  if (runs.empty()) {
    out << "no runs\n";
    return;
  }
  std::string text = report::history_header(true);
  for (const FleetRunSummary& r : runs) {
    db::RunSummary shown = r.summary;
    shown.start_utc = r.start_at;  // the fleet's order and time scale
    report::append_history_line(text, shown, true);
  }
  out << text;
}

}  // namespace hilt::report
