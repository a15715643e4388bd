#pragma once
// Everything the run report shows, as plain data: the renderer (report_html) turns it into one
// self-contained HTML page, and the builder (report.hpp) fills it from the results database and
// the capture files. Keeping the two apart lets each be tested on its own.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/measurement.hpp"
#include "core/verdict.hpp"
#include "harness/report/svg_plot.hpp"

namespace hilt::report {

// A measurement as the report lists it: the record itself, with the step it belongs to.
struct ReportMeasurement {
  int step_index = 0;
  std::string step_name;
  Measurement measurement;
};

struct ReportStep {
  int index = 0;
  std::string name;
  std::string status;
  std::string start_utc;
  std::string end_utc;
  std::string message;
};

struct ReportArtifact {
  std::string kind;
  std::string path;
  std::int64_t size_bytes = 0;
  std::string sha256;
};

// Who, what, where and with which software: the traceability block.
struct ReportTraceability {
  std::string run_id;
  std::string unit_serial;
  std::string unit_model;
  std::string station_name;
  std::string station_description;
  std::string station_config_sha256;
  std::string procedure_name;
  std::string procedure_version;
  std::string procedure_sha256;
  std::string software_version;
  std::string git_hash;
  std::string host;
  std::string operator_name;
  std::string start_utc;
  std::string end_utc;
  std::string status;  // running, passed, failed, aborted, error, interrupted
  std::string reason;
};

// A titled group of plots with a short explanation.
struct ReportSection {
  std::string title;
  std::string text;  // one paragraph, plain text
  std::vector<Plot> plots;
  std::vector<std::string> notes;  // plain-text remarks (e.g. "capture not found")
};

struct ReportData {
  std::string title;
  ReportTraceability trace;
  std::vector<ReportMeasurement> measurements;
  std::vector<ReportStep> steps;
  std::vector<ReportArtifact> artifacts;
  std::vector<ReportSection> sections;
  std::vector<std::string> warnings;  // shown near the top (missing captures, analysis failures)
  std::string generated_utc;
  std::string generator;  // "hilt 0.1.0 (abc123)"
};

}  // namespace hilt::report
