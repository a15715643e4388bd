#include "harness/report/record_formats.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "db/json_records.hpp"
#include "db/results_store.hpp"
#include "harness/report/measurement_text.hpp"

namespace hilt::report {

using namespace hilt::db;  // the records these formats show
namespace {

using nlohmann::json;

std::string limits_text(const Measurement& m) {
  const std::string text = format_limit(m.low, m.high, m.expected, m.marginal_low, m.marginal_high);
  return text.empty() ? "-" : text;
}

// An empty CSV cell for a value that could not be computed (as the database stores NULL).
std::string number_cell(double value) { return std::isnan(value) ? "" : format_number(value); }

// Pads to `width` characters (UTF-8 continuation bytes do not count: "±" is one column).
std::string pad(std::string text, std::size_t width) {
  std::size_t columns = 0;
  for (const char c : text) columns += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  if (columns < width) text.append(width - columns, ' ');
  return text;
}

}  // namespace

void write_sync_status_text(std::ostream& out, const FleetSyncStatus& s) {
  out << "station " << s.station_uuid << '\n';
  out << "  pending       " << s.pending << (s.pending == 1 ? " run" : " runs");
  if (s.pending > 0) out << " (oldest started " << s.oldest_pending_utc << ")";
  out << "\n  server        " << (s.target.empty() ? "(no sync tried yet)" : s.target);
  out << "\n  last success  "
      << (s.last_success_utc.empty() ? std::string("never") : s.last_success_utc);
  if (s.last_attempt_ok()) out << " (" << s.last_uploaded << " runs uploaded)";
  out << "\n  last error    ";
  if (s.last_error.empty()) {
    out << "none";
  } else {
    out << s.last_error_utc << ": " << escape_control(s.last_error);
    if (s.last_attempt_ok()) out << " (since resolved)";
  }
  out << '\n';
}

std::string sync_status_json(const FleetSyncStatus& s) {
  return dump_json(json{{"station_uuid", s.station_uuid},
                        {"pending", s.pending},
                        {"oldest_pending_utc", text_or_null(s.oldest_pending_utc)},
                        {"target", s.target},
                        {"ok", s.last_attempt_ok()},
                        {"last_attempt_utc", text_or_null(s.last_attempt_utc)},
                        {"last_success_utc", text_or_null(s.last_success_utc)},
                        {"last_uploaded", s.last_uploaded},
                        {"last_error", s.last_error},
                        {"last_error_utc", text_or_null(s.last_error_utc)}},
                   -1);
}

std::vector<std::string> describe_open(const ResultsStore& store) {
  const OpenReport& report = store.open_report();
  std::vector<std::string> lines;
  if (report.version_found > 0 && report.version_found != report.version_now) {
    std::string line = "database " + store.path().string() + ": migrated from schema version " +
                       std::to_string(report.version_found) + " to " +
                       std::to_string(report.version_now);
    if (report.backup) line += "; backup " + report.backup->string();
    lines.push_back(line);
  }
  for (const RunId run : report.interrupted_runs) {
    lines.push_back("database " + store.path().string() + ": run " + std::to_string(run) +
                    " was left running by a process that is gone; marked interrupted");
  }
  return lines;
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  quoted += '"';
  return quoted;
}

namespace {
// Appends `text` with control characters escaped as \xNN; returns the display columns
// it takes (UTF-8 continuation bytes take none). Runs without control characters go in whole.
std::size_t append_escaped(std::string& line, std::string_view text) {
  std::size_t columns = 0;
  while (!text.empty()) {
    std::size_t run = 0;
    while (run < text.size()) {
      const auto byte = static_cast<unsigned char>(text[run]);
      if (byte < 0x20 || byte == 0x7f) break;
      columns += (byte & 0xC0) != 0x80;
      ++run;
    }
    line.append(text.data(), run);
    if (run == text.size()) break;
    char hex[8];
    std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(text[run]));
    line += hex;
    columns += 4;
    text.remove_prefix(run + 1);
  }
  return columns;
}

}  // namespace

std::string escape_control(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  append_escaped(out, text);
  return out;
}

namespace {

// Fixed column widths so that a listing can be streamed; longer values push their line only.
constexpr std::size_t kUnitWidth = 16;
constexpr std::size_t kProcedureWidth = 24;

constexpr std::size_t kStationWidth = 14;

void write_history_header(std::ostream& out) { out << history_header(false); }

void append_int(std::string& line, long long value, std::size_t width) {
  char digits[24];
  const auto end = std::to_chars(digits, digits + sizeof digits, value).ptr;
  const auto length = static_cast<std::size_t>(end - digits);
  if (length < width) line.append(width - length, ' ');  // right-aligned
  line.append(digits, length);
}

void pad_to(std::string& line, std::size_t columns, std::size_t width) {
  if (columns < width) line.append(width - columns, ' ');
}

void append_field(std::string& line, std::string_view text, std::size_t width) {
  pad_to(line, append_escaped(line, text), width);
}

}  // namespace

std::string history_header(bool with_station) {
  return (with_station ? pad("STATION", kStationWidth + 2) : std::string()) + pad("RUN", 7) +
         pad("START (UTC)", 26) + pad("UNIT", kUnitWidth + 2) +
         pad("PROCEDURE", kProcedureWidth + 2) + pad("STATUS", 12) + "PASS FAIL INFO MARG\n";
}

// One line per run, appended to a buffer that the caller writes out in large pieces (100 000 runs:
// a string per field and a stream write per line were half of `hilt history`'s time).
void append_history_line(std::string& out, const RunSummary& r, bool with_station) {
  if (with_station) append_field(out, r.station_name, kStationWidth + 2);
  const std::size_t start = out.size();
  append_int(out, r.id, 0);
  pad_to(out, out.size() - start, 7);
  append_field(out, r.start_utc, 26);
  append_field(out, r.unit_serial, kUnitWidth + 2);
  std::size_t procedure_columns = append_escaped(out, r.procedure_name);
  out += ' ';
  procedure_columns += 1 + append_escaped(out, r.procedure_version);
  pad_to(out, procedure_columns, kProcedureWidth + 2);
  append_field(out, to_string(r.status), 12);
  append_int(out, r.pass_count, 4);
  out += ' ';
  append_int(out, r.fail_count, 4);
  out += ' ';
  append_int(out, r.none_count, 4);
  out += ' ';
  append_int(out, r.marginal_count, 4);
  if (!r.socket.empty()) {  // a unit of a batch: its socket and the batch (short, as git's ids)
    out += "  socket ";
    append_escaped(out, r.socket);
    out += " of batch ";
    out += r.batch_uuid.substr(0, 13);
  }
  out += '\n';
}

void write_history_text(std::ostream& out, const std::vector<RunSummary>& runs) {
  if (runs.empty()) {
    out << "no runs\n";
    return;
  }
  write_history_header(out);
  std::string text;
  for (const RunSummary& r : runs) append_history_line(text, r, false);
  out << text;
}

void write_history_json(std::ostream& out, const std::vector<RunSummary>& runs) {
  json list = json::array();
  for (const RunSummary& r : runs) list.push_back(to_json(r));
  out << dump_json(list, 2) << '\n';
}

std::size_t write_history(std::ostream& out, bool as_json, const ResultsStore& store,
                          const HistoryFilter& filter) {
  std::size_t rows = 0;
  if (as_json) {
    out << "[";
    store.for_each_run(filter, [&](const RunSummary& r) {
      out << (rows++ == 0 ? "\n" : ",\n") << dump_json(to_json(r), -1);
    });
    out << (rows == 0 ? "]\n" : "\n]\n");
    return rows;
  }
  constexpr std::size_t kFlushBytes = 1 << 16;
  std::string text;
  text.reserve(kFlushBytes + 4096);
  store.for_each_run(filter, [&](const RunSummary& r) {
    if (rows++ == 0) write_history_header(out);
    append_history_line(text, r, false);
    if (text.size() >= kFlushBytes) {
      out.write(text.data(), static_cast<std::streamsize>(text.size()));
      text.clear();
    }
  });
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (rows == 0) out << "no runs\n";
  return rows;
}

void write_run_text(std::ostream& out, const RunRecord& run) {
  const RunSummary& s = run.summary;
  out << "run " << s.id << ": " << to_string(s.status) << (s.marginal() ? " (marginal)" : "");
  if (!s.reason.empty()) out << " (" << escape_control(s.reason) << ")";
  out << "\n  unit       " << escape_control(s.unit_serial);
  if (!s.unit_model.empty()) out << " (" << escape_control(s.unit_model) << ")";
  out << "\n  station    " << escape_control(s.station_name) << "  config sha256 "
      << run.station_config_sha256 << "\n  procedure  " << escape_control(s.procedure_name) << " "
      << escape_control(s.procedure_version) << "  sha256 " << run.procedure_sha256
      << "\n  operator   " << escape_control(s.operator_name) << "\n  software   "
      << escape_control(run.software_version) << " (" << escape_control(run.git_hash) << ")  host "
      << escape_control(run.host) << " pid " << run.pid << "\n  time       " << s.start_utc
      << " .. " << (s.end_utc.empty() ? "(running)" : s.end_utc) << "\n  uuid       " << run.uuid
      << "  fleet: "
      << (!run.fleet_synced_utc.empty()     ? "acknowledged " + run.fleet_synced_utc
          : s.status == RunStatus::kRunning ? std::string("not yet (running)")
                                            : std::string("pending"))
      << "\n  verdicts   pass " << s.pass_count << ", marginal " << s.marginal_count << ", fail "
      << s.fail_count << ", info " << s.none_count << '\n';
  if (!s.batch_uuid.empty()) {
    out << "  batch      " << s.batch_uuid << ", socket " << escape_control(s.socket) << " of "
        << run.batch.size() << ":";
    for (const RunSummary& r : run.batch)
      out << "\n    socket " << escape_control(r.socket) << "  run " << r.id << "  "
          << escape_control(r.unit_serial) << "  " << to_string(r.status)
          << (r.marginal() ? " (marginal)" : "") << (r.id == s.id ? "  (this run)" : "");
    out << '\n';
  }
  for (const StepRecord& step : run.steps) {
    out << "\nstep " << step.index << " " << escape_control(step.name) << ": "
        << to_string(step.status) << "  " << step.start_utc << " .. "
        << (step.end_utc.empty() ? "-" : step.end_utc);
    if (!step.message.empty()) out << "  " << escape_control(step.message);
    out << '\n';
    for (const MeasurementRecord& record : step.measurements) {
      const Measurement& m = record.measurement;
      std::string value = m.expected ? (m.value != 0 ? "true" : "false") : format_number(m.value);
      if (m.std_error) value += " ± " + format_number(*m.std_error);
      if (!m.unit.empty()) value += " " + escape_control(m.unit);
      out << "  " << pad(escape_control(m.name), 28) << " " << pad(value, 28) << " "
          << pad(limits_text(m), 26) << " " << to_string(m.verdict) << '\n';
    }
  }
  if (!run.artifacts.empty()) out << "\nartifacts\n";
  for (const ArtifactRecord& a : run.artifacts) {
    out << "  " << pad(escape_control(a.artifact.kind), 10) << " "
        << escape_control(a.artifact.path) << "  " << a.artifact.size_bytes << " bytes  sha256 "
        << a.artifact.sha256
        << (a.artifact.complete ? "" : "  (incomplete: its writer stopped first)") << '\n';
  }
  if (!run.events.empty()) out << "\nevents\n";
  for (const RunEventRecord& e : run.events) {
    out << "  " << e.recorded_utc << "  " << pad(escape_control(e.event.kind), 6) << " "
        << escape_control(e.event.actor) << " (" << escape_control(e.event.client) << ")";
    if (!e.event.detail.empty()) out << "  " << escape_control(e.event.detail);
    out << '\n';
  }
}

void write_run_json(std::ostream& out, const RunRecord& run) {
  out << dump_json(to_json(run), 2) << '\n';
}

std::size_t write_export(std::ostream& out, ExportFormat format, const ResultsStore& store,
                         const ExportFilter& filter) {
  std::size_t rows = 0;
  if (format == ExportFormat::csv) {
    out << "run_id,unit,station,procedure,procedure_version,run_start_utc,run_status,step_index,"
           "step,measurement,value,unit_of_value,low,high,expected,std_error,verdict,marginal_low,"
           "marginal_high,batch,socket\n";
    store.export_rows(filter, [&](const ExportRow& r) {
      const Measurement& m = r.measurement;
      auto optional_text = [](const std::optional<double>& v) {
        return v ? number_cell(*v) : std::string();
      };
      out << r.run << ',' << csv_field(r.unit_serial) << ',' << csv_field(r.station_name) << ','
          << csv_field(r.procedure_name) << ',' << csv_field(r.procedure_version) << ','
          << r.run_start_utc << ',' << to_string(r.run_status) << ',' << r.step_index << ','
          << csv_field(r.step_name) << ',' << csv_field(m.name) << ',' << number_cell(m.value)
          << ',' << csv_field(m.unit) << ',' << optional_text(m.low) << ',' << optional_text(m.high)
          << ',' << (m.expected ? (*m.expected ? "true" : "false") : "") << ','
          << optional_text(m.std_error) << ',' << to_string(m.verdict) << ','
          << optional_text(m.marginal_low) << ',' << optional_text(m.marginal_high) << ','
          << r.batch_uuid << ',' << csv_field(r.socket) << '\n';
      ++rows;
    });
    return rows;
  }
  // JSON: one array, written row by row so that a large export never sits in memory.
  out << "[";
  store.export_rows(filter, [&](const ExportRow& r) {
    json j = to_json(r.measurement);
    j["measurement"] = j["name"];
    j.erase("name");
    j["unit_of_value"] = j["unit"];
    j["run_id"] = r.run;
    j["unit"] = r.unit_serial;
    j["station"] = r.station_name;
    j["procedure"] = r.procedure_name;
    j["procedure_version"] = r.procedure_version;
    j["run_start_utc"] = r.run_start_utc;
    j["run_status"] = to_string(r.run_status);
    j["step_index"] = r.step_index;
    j["step"] = r.step_name;
    j["batch_uuid"] = text_or_null(r.batch_uuid);
    j["socket"] = r.socket;
    out << (rows == 0 ? "\n" : ",\n") << dump_json(j, -1);
    ++rows;
  });
  out << (rows == 0 ? "]\n" : "\n]\n");
  return rows;
}

}  // namespace hilt::report
