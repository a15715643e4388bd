#include "harness/report/report.hpp"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <future>
#include <system_error>

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "core/utc_time.hpp"
#include "core/version.hpp"
#include "harness/report/atomic_file.hpp"
#include "harness/report/report_capture.hpp"
#include "harness/report/report_html.hpp"
#include "harness/report/report_sections.hpp"

namespace hilt::report {
namespace {

namespace fs = std::filesystem;

template <typename T>
void append(std::vector<T>& to, std::vector<T> from) {
  for (T& x : from) to.push_back(std::move(x));
}

// The file an artifact path names: as given (absolute, or relative to the base directory), else
// relative to the database's directory. nullopt when neither exists.
std::optional<fs::path> resolve_artifact(const std::string& recorded, const fs::path& db_path,
                                         const ReportOptions& options) {
  const fs::path path(recorded);
  std::error_code ec;
  if (path.is_absolute()) {
    if (fs::exists(path, ec)) return path;
    return std::nullopt;
  }
  const fs::path base =
      options.artifact_base_dir.empty() ? fs::current_path() : options.artifact_base_dir;
  if (fs::exists(base / path, ec)) return base / path;
  const fs::path beside_db = db_path.parent_path() / path;
  if (fs::exists(beside_db, ec)) return beside_db;
  return std::nullopt;
}

ReportTraceability traceability(const db::RunRecord& r) {
  ReportTraceability t;
  t.run_id = std::to_string(r.summary.id);
  t.unit_serial = r.summary.unit_serial;
  t.unit_model = r.summary.unit_model;
  t.station_name = r.summary.station_name;
  t.station_description = r.station_description;
  t.station_config_sha256 = r.station_config_sha256;
  t.procedure_name = r.summary.procedure_name;
  t.procedure_version = r.summary.procedure_version;
  t.procedure_sha256 = r.procedure_sha256;
  t.software_version = r.software_version;
  t.git_hash = r.git_hash;
  t.host = r.host + (r.pid != 0 ? " (pid " + std::to_string(r.pid) + ")" : "");
  t.operator_name = r.summary.operator_name;
  t.start_utc = r.summary.start_utc;
  t.end_utc = r.summary.end_utc;
  t.status = std::string(to_string(r.summary.status));
  t.reason = r.summary.reason;
  return t;
}

// Reads and analyses the captures of one kind, once each; problems become warnings.
std::vector<ReportCapture> load_captures(const db::RunRecord& record, std::string_view kind,
                                         const fs::path& db_path, const ReportOptions& options,
                                         std::vector<std::string>& warnings) {
  std::vector<ReportCapture> captures;
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind != kind) continue;
    const std::string& recorded = a.artifact.path;
    const std::optional<fs::path> file = resolve_artifact(recorded, db_path, options);
    if (!file) {
      warnings.push_back(std::string(kind) + " " + recorded +
                         " not found: its plots are missing from this report");
      continue;
    }
    try {
      // The file is hashed on a second thread while this one parses it.
      std::future<std::string> sha;
      if (options.verify_capture_hashes && !a.artifact.sha256.empty())
        sha = std::async(std::launch::async, [&file] { return sha256_file_hex(*file); });
      std::optional<estimation::CaptureAnalysis> known;
      if (options.analysed) known = options.analysed->take(*file);
      ReportCapture capture =
          known ? ReportCapture{recorded, std::move(*known)} : load_report_capture(*file, recorded);
      if (sha.valid()) {
        const std::string hex = sha.get();
        if (hex != a.artifact.sha256) {
          if (known) capture = load_report_capture(*file, recorded);  // plot what the file holds
          warnings.push_back(std::string(kind) + " " + file->string() +
                             " has changed since it was recorded (sha256 " + hex + ", recorded " +
                             a.artifact.sha256 + "): plotted anyway, do not trust it");
        }
      }
      captures.push_back(std::move(capture));
      if (captures.back().series().points.empty()) {
        warnings.push_back(std::string(kind) + " " + recorded + " holds no NAV frames");
      }
    } catch (const hilt::Error& e) {
      warnings.push_back(std::string(kind) + " " + recorded +
                         " could not be analysed: " + e.what());
    }
  }
  return captures;
}

void add_steps_and_measurements(const db::RunRecord& record, ReportData& data) {
  for (const db::StepRecord& s : record.steps) {
    data.steps.push_back(
        {s.index, s.name, std::string(to_string(s.status)), s.start_utc, s.end_utc, s.message});
    for (const db::MeasurementRecord& mr : s.measurements) {
      data.measurements.push_back({s.index, s.name, mr.measurement});
    }
  }
  for (const db::ArtifactRecord& a : record.artifacts) {
    data.artifacts.push_back(
        {a.artifact.kind, a.artifact.path, a.artifact.size_bytes, a.artifact.sha256});
  }
}

// A run that is not finished: what the verdict covers.
std::optional<std::string> status_warning(RunStatus status) {
  switch (status) {
    case RunStatus::kRunning:
      return "The run is still running (or its process died and no later open of the database has "
             "marked it interrupted yet): this report shows what was committed so far.";
    case RunStatus::kInterrupted:
    case RunStatus::kAborted:
    case RunStatus::kError:
      return "The run did not complete (" + std::string(to_string(status)) +
             "): the verdict covers only the steps that finished.";
    default:
      return std::nullopt;
  }
}

// The plots of the captures before compensation, then of the verification captures.
void add_capture_sections(const db::RunRecord& record, const fs::path& db_path,
                          const ReportOptions& options, ReportData& data) {
  const std::vector<ReportCapture> before =
      load_captures(record, to_string(ArtifactKind::kCapture), db_path, options, data.warnings);
  const std::vector<ReportCapture> after = load_captures(
      record, to_string(ArtifactKind::kVerifyCapture), db_path, options, data.warnings);
  if (before.empty() && after.empty()) {
    data.warnings.push_back("No capture of this run could be read: the report has no plots.");
  }
  if (!before.empty()) append(data.sections, capture_sections(before, "before compensation"));
  if (!after.empty()) {
    append(data.sections, capture_sections(after, "after compensation (verification)"));
  }
}

}  // namespace

std::string report_file_name(db::RunId run) {
  return "run-" + std::to_string(run) + "-report.html";
}

ReportData build_run_report(const db::ResultsStore& store, db::RunId run,
                            const ReportOptions& options) {
  const db::RunRecord record = store.run(run);
  ReportData data;
  data.trace = traceability(record);
  data.title = "hilt run " + data.trace.run_id + " \u2014 unit " +
               (data.trace.unit_serial.empty() ? "?" : data.trace.unit_serial) + " \u2014 " +
               data.trace.procedure_name;
  data.generated_utc = utc_now(false);
  data.generator = std::string("hilt ") + kVersion + " (" + kGitHash + ")";
  add_steps_and_measurements(record, data);
  if (auto warning = status_warning(record.summary.status)) data.warnings.push_back(*warning);
  add_capture_sections(record, store.path(), options, data);
  return data;
}

fs::path default_report_dir(const db::ResultsStore& store, db::RunId run,
                            const ReportOptions& options) {
  const db::RunRecord record = store.run(run);
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind != to_string(ArtifactKind::kCapture) &&
        a.artifact.kind != to_string(ArtifactKind::kVerifyCapture))
      continue;
    if (auto file = resolve_artifact(a.artifact.path, store.path(), options)) {
      return file->parent_path().empty() ? fs::current_path() : file->parent_path();
    }
  }
  return fs::current_path();
}

fs::path write_run_report(db::ResultsStore& store, db::RunId run, const fs::path& out_dir,
                          const ReportOptions& options) {
  const ReportData data = build_run_report(store, run, options);
  const std::string html = render_report_html(data);

  const fs::path path = fs::absolute(out_dir / report_file_name(run)).lexically_normal();
  write_atomically(path, html, "report");

  if (!options.record_artifact) return path;
  const std::string sha = sha256_hex(html);
  const db::RunRecord record = store.run(run);
  const db::ArtifactRecord* newest = nullptr;
  for (const db::ArtifactRecord& a : record.artifacts) {
    if (a.artifact.kind == to_string(ArtifactKind::kReport) && a.artifact.path == path.string())
      newest = &a;
  }
  if (newest == nullptr || newest->artifact.sha256 != sha) {
    store.add_artifact(run, {std::string(to_string(ArtifactKind::kReport)), path.string(),
                             static_cast<std::int64_t>(html.size()), sha});
  }
  return path;
}

std::filesystem::path write_end_of_run_report(db::ResultsStore& store, db::RunId run,
                                              const std::filesystem::path& out_dir,
                                              estimation::AnalysedCaptures& analysed) {
  ReportOptions options;
  options.analysed = &analysed;
  // The run's captures were hashed as they were written and recorded with that hash moments ago:
  // reading them back only to hash them again is the cost this saves (`hilt report RUN` checks).
  options.verify_capture_hashes = false;
  return write_run_report(store, run, out_dir, options);
}

}  // namespace hilt::report
