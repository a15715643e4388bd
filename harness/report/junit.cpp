#include "harness/report/junit.hpp"

#include <cstdio>
#include <ctime>
#include <optional>
#include <string>

#include "harness/report/measurement_text.hpp"
#include "harness/report/svg_plot.hpp"

namespace hilt::report {
namespace {

// Escaped for an attribute or text; the control characters XML 1.0 cannot hold (a serial number
// typed with one) become \xNN, as `hilt show` writes them.
std::string attr(std::string_view text) {
  std::string clean;
  clean.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && c != '\t' && c != '\n' && c != '\r') || byte == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", byte);
      clean += hex;
    } else {
      clean += c;
    }
  }
  return escape_xml(clean);
}

// Seconds since 1970 of a stored UTC time ("2026-12-12T22:44:46.123Z"); nullopt when empty or
// not of that form.
std::optional<double> utc_seconds(const std::string& utc) {
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(utc.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) != 7)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm)) + ms / 1000.0;
}

// Duration in seconds between two stored times, 0 when either is missing.
std::string seconds_between(const std::string& start, const std::string& end) {
  const std::optional<double> a = utc_seconds(start), b = utc_seconds(end);
  const double s = a && b && *b > *a ? *b - *a : 0.0;
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s);
  return text;
}

// "dt_ge_s = 0.003 s, limit |x| <= 0.002 (s)": value, limit and unit, as `hilt show` reads them.
std::string measurement_text(const hilt::Measurement& m) {
  std::string value =
      m.expected ? (m.value != 0 ? "true" : "false") : report::format_number(m.value);
  if (!m.unit.empty()) value += " " + m.unit;
  std::string text = m.name + " = " + value;
  const std::string limit =
      report::format_limit(m.low, m.high, m.expected, m.marginal_low, m.marginal_high);
  if (!limit.empty()) text += ", limit " + limit + (m.unit.empty() ? "" : " (" + m.unit + ")");
  return text;
}

struct Counts {
  int tests = 0, failures = 0, errors = 0, skipped = 0;
  void add(const Counts& c) {
    tests += c.tests;
    failures += c.failures;
    errors += c.errors;
    skipped += c.skipped;
  }
};

void property(std::string& out, const char* name, const std::string& value) {
  out += "      <property name=\"";
  out += name;
  out += "\" value=\"" + attr(value) + "\"/>\n";
}

void properties(std::string& out, const db::RunRecord& run) {
  const db::RunSummary& s = run.summary;
  out += "    <properties>\n";
  property(out, "run_id", std::to_string(s.id));
  property(out, "run_uuid", run.uuid);
  property(out, "run_status",
           std::string(to_string(s.status)) + (s.marginal() ? " (marginal)" : ""));
  if (!s.reason.empty()) property(out, "run_reason", s.reason);
  property(out, "unit_serial", s.unit_serial);
  if (!s.unit_model.empty()) property(out, "unit_model", s.unit_model);
  property(out, "station", s.station_name);
  property(out, "station_config_sha256", run.station_config_sha256);
  property(out, "procedure", s.procedure_name);
  property(out, "procedure_version", s.procedure_version);
  property(out, "procedure_sha256", run.procedure_sha256);
  property(out, "software_version", run.software_version);
  property(out, "git_hash", run.git_hash);
  property(out, "operator", s.operator_name);
  out += "    </properties>\n";
}

// One step: a testcase per measurement, and one for the step itself when it erred, aborted, was
// interrupted or skipped, or failed without a failing measurement (a compensation refused).
Counts step_cases(std::string& out, const db::StepRecord& step) {
  Counts c;
  const std::string classname = attr(step.name);
  bool failed_measurement = false;
  for (const db::MeasurementRecord& record : step.measurements) {
    const hilt::Measurement& m = record.measurement;
    ++c.tests;
    out +=
        "    <testcase name=\"" + attr(m.name) + "\" classname=\"" + classname + "\" time=\"0\">\n";
    if (m.verdict == Verdict::kFail) {
      ++c.failures;
      failed_measurement = true;
      out += "      <failure type=\"limit\" message=\"" + attr(measurement_text(m)) + "\"/>\n";
    } else if (m.verdict == Verdict::kMarginal) {
      out += "      <system-out>marginal: " + attr(measurement_text(m)) + "</system-out>\n";
    } else if (m.name == "attempts" && !step.message.empty()) {
      // A retried step (docs/procedures.md, "Retries"): why each attempt but the last ended.
      out += "      <system-out>" + attr(measurement_text(m) + ": " + step.message) +
             "</system-out>\n";
    } else {
      out += "      <system-out>" + attr(measurement_text(m)) + "</system-out>\n";
    }
    out += "    </testcase>\n";
  }
  const std::string message = step.message.empty()
                                  ? std::string(to_string(step.status))
                                  : std::string(to_string(step.status)) + ": " + step.message;
  const char* element = nullptr;
  switch (step.status) {
    case StepStatus::kError:
    case StepStatus::kAborted:
    case StepStatus::kInterrupted:
      element = "error";
      ++c.errors;
      break;
    case StepStatus::kSkipped:
      element = "skipped";
      ++c.skipped;
      break;
    case StepStatus::kFailed:
      if (failed_measurement) return c;
      element = "failure";
      ++c.failures;
      break;
    default:
      return c;
  }
  ++c.tests;
  out += "    <testcase name=\"" + classname + "\" classname=\"" + classname + "\" time=\"" +
         seconds_between(step.start_utc, step.end_utc) + "\">\n      <" + element + " type=\"" +
         std::string(to_string(step.status)) + "\" message=\"" + attr(message) + "\"/>\n" +
         "    </testcase>\n";
  return c;
}

}  // namespace

void write_junit(std::ostream& out, const std::vector<db::RunRecord>& runs) {
  std::string suites;
  Counts total;
  double total_time = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const db::RunRecord& run = runs[i];
    const db::RunSummary& s = run.summary;
    std::string cases;
    Counts c;
    for (const db::StepRecord& step : run.steps) c.add(step_cases(cases, step));
    total.add(c);
    const std::string time = seconds_between(s.start_utc, s.end_utc);
    total_time += std::stod(time);
    // JUnit's timestamp is ISO 8601 without a zone (the XSD's xs:dateTime): the stored UTC time
    // without its milliseconds and Z.
    const std::string timestamp = s.start_utc.substr(0, 19);
    suites += "  <testsuite name=\"" +
              attr(s.procedure_name + " " + s.procedure_version + " / " + s.unit_serial) +
              "\" id=\"" + std::to_string(i) + "\" package=\"" + attr(s.station_name) +
              "\" tests=\"" + std::to_string(c.tests) + "\" failures=\"" +
              std::to_string(c.failures) + "\" errors=\"" + std::to_string(c.errors) +
              "\" skipped=\"" + std::to_string(c.skipped) + "\" time=\"" + time +
              "\" timestamp=\"" + attr(timestamp) + "\" hostname=\"" +
              attr(run.host.empty() ? std::string("localhost") : run.host) + "\">\n";
    properties(suites, run);
    suites += cases;
    suites += "  </testsuite>\n";
  }
  char time[32];
  std::snprintf(time, sizeof time, "%.3f", total_time);
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"hilt\" tests=\""
      << total.tests << "\" failures=\"" << total.failures << "\" errors=\"" << total.errors
      << "\" time=\"" << time << "\">\n"
      << suites << "</testsuites>\n";
}

}  // namespace hilt::report
