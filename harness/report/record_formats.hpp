#pragma once
// How history, show and export look: human text, JSON for scripts, CSV for spreadsheets and SPC.
// Text escapes control characters so that one run stays one line; JSON and CSV keep every string
// verbatim (CSV quotes per RFC 4180: fields with a comma, quote, CR or LF are quoted, quotes
// doubled; lines end with LF).
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "db/records.hpp"

namespace hilt::db {
class ResultsStore;
}

namespace hilt::report {

void write_history_text(std::ostream& out, const std::vector<db::RunSummary>& runs);
void write_history_json(std::ostream& out, const std::vector<db::RunSummary>& runs);
// `hilt history`: streams the runs (text lines or a JSON array); returns how many.
std::size_t write_history(std::ostream& out, bool as_json, const db::ResultsStore& store,
                          const db::HistoryFilter& filter);
// The listing's header line and one run's line appended to `out`; with_station adds a STATION
// column first (`hilt history --fleet`).
std::string history_header(bool with_station);
void append_history_line(std::string& out, const db::RunSummary& run, bool with_station);
void write_run_text(std::ostream& out, const db::RunRecord& run);
void write_run_json(std::ostream& out, const db::RunRecord& run);

enum class ExportFormat { csv, json };
// Streams the export table; returns the number of rows written.
std::size_t write_export(std::ostream& out, ExportFormat format, const db::ResultsStore& store,
                         const db::ExportFilter& filter);

// `hilt sync --status`: the outbox and the outcome of the last attempts. The JSON object (one
// line) is also what the operator panel shows: pending, last_success_utc, last_error, ...
void write_sync_status_text(std::ostream& out, const db::FleetSyncStatus& status);
std::string sync_status_json(const db::FleetSyncStatus& status);

// What an open did that the user should hear about (migration and its backup, runs marked
// interrupted), one message per line; empty when nothing happened. For stderr.
std::vector<std::string> describe_open(const db::ResultsStore& store);

// One CSV field, quoted when needed. (Numbers and limits: db/measurement_text.hpp.)
std::string csv_field(std::string_view text);
// Control characters (and DEL) as \xNN, so that text output cannot be split or recoloured.
std::string escape_control(std::string_view text);

}  // namespace hilt::report
