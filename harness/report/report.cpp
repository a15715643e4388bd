#include "harness/report/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <system_error>

#include "core/error.hpp"
#include "core/sha256.hpp"
#include "core/version.hpp"
#include "estimation/analysis.hpp"
#include "harness/report/report_capture.hpp"
#include "harness/report/report_estimation.hpp"
#include "harness/report/report_html.hpp"
#include "harness/report/report_plots.hpp"

namespace hilt::harness {
namespace {

namespace fs = std::filesystem;

[[maybe_unused]] std::string fixed(double value, int decimals) {
  if (std::abs(value) < 0.5 * std::pow(10.0, -decimals)) value = 0;  // no "-0.00"
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string now_utc() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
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

using EstimatorResults = std::vector<std::optional<estimation::AnalysisResult>>;

std::string micro(double seconds) { return fixed(seconds * 1e6, 2); }

// Re-analyses the capture with the estimation library and plots its events and fits where it has
// them (the display fits stay where it has none, with its reason); keeps its result (or nullopt)
// in `results` for the stair line.
void apply_estimation(AnalysedCapture& capture, const fs::path& file, EstimatorResults& results) {
  try {
    estimation::AnalysisResult r = estimation::analyze_capture(file);
    const CaptureEvents events = events_from_analysis(r);
    if (r.gyro_encoder) {
      const estimation::GyroEncoderResult& g = *r.gyro_encoder;
      capture.events.turn_rounds = events.turn_rounds;
      capture.estimator_turn_rounds = true;
      capture.turn_round_notes.push_back(
          "estimation library: dt_ge " + micro(g.delay_s) + " ± " + micro(g.stderr_s) + " µs, h " +
          fixed(g.hysteresis_deg * 1e3, 4) + " ± " + fixed(g.hysteresis_stderr_deg * 1e3, 4) +
          " mdeg" + (g.hysteresis_significant ? " (significant)" : "") + ", linear: " +
          (g.linearity_checked ? (g.linear ? "yes" : "NO") : "not checked (one rate)"));
      for (const std::string& note : g.notes) capture.turn_round_notes.push_back(note);
    } else {
      capture.turn_round_notes.push_back("estimation library: no gyro-encoder result (" +
                                         r.gyro_encoder_reason + "); display fits shown");
    }
    if (r.gyro_accel) {
      const estimation::GyroAccelResult& g = *r.gyro_accel;
      capture.events.flips = events.flips;
      capture.events.gravity_mps2 = events.gravity_mps2;
      capture.estimator_flips = true;
      capture.flip_notes.push_back(
          "estimation library: dt_ga " + micro(g.delay_s) + " ± " + micro(g.stderr_s) +
          " µs over " + std::to_string(g.flips.size()) + " flips, consistent: " +
          (g.consistency_checked ? (g.consistent ? "yes" : "NO") : "not checked"));
      for (const std::string& note : g.notes) capture.flip_notes.push_back(note);
    } else {
      capture.flip_notes.push_back("estimation library: no gyro-accelerometer result (" +
                                   r.gyro_accel_reason + "); display fits shown");
    }
    results.push_back(std::move(r));
  } catch (const hilt::Error& e) {
    capture.turn_round_notes.push_back(std::string("estimation library failed: ") + e.what() +
                                       "; display fits shown");
    results.push_back(std::nullopt);
  }
}

// The estimator's stair line and per-rate stairs over all the captures of a kind, when it has a
// gyro-encoder result for every one of them: its own line for one capture, a weighted line
// through all their per-rate stairs for several (e.g. one capture per rate).
CaptureSectionOptions section_options(std::string context, const EstimatorResults& results) {
  CaptureSectionOptions options;
  options.context = std::move(context);
  const bool all =
      !results.empty() && std::all_of(results.begin(), results.end(),
                                      [](const auto& r) { return r && r->gyro_encoder; });
  if (!all) return options;
  if (results.size() == 1) {
    options.line = stair_line_from_analysis(*results[0]);
    options.rates = rate_stairs_from_analysis(*results[0]);
    return options;
  }
  std::vector<RateStair> rates;
  for (const auto& r : results) {
    for (const RateStair& s : rate_stairs_from_analysis(*r)) rates.push_back(s);
  }
  std::sort(rates.begin(), rates.end(),
            [](const RateStair& a, const RateStair& b) { return a.rate_dps < b.rate_dps; });
  options.rates = rates;
  options.line = fit_stair_line(rates);
  if (options.line) options.line->source = "weighted fit of the estimator's per-rate stairs";
  return options;
}

// Loads and analyses the captures of one kind; problems become warnings.
std::vector<AnalysedCapture> analyse_captures(const db::RunRecord& record, std::string_view kind,
                                              const fs::path& db_path, const ReportOptions& options,
                                              std::vector<std::string>& warnings,
                                              EstimatorResults& results) {
  std::vector<AnalysedCapture> captures;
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
      if (options.verify_capture_hashes && !a.artifact.sha256.empty()) {
        const std::string sha = sha256_file_hex(*file);
        if (sha != a.artifact.sha256) {
          warnings.push_back(std::string(kind) + " " + file->string() +
                             " has changed since it was recorded (sha256 " + sha + ", recorded " +
                             a.artifact.sha256 + "): plotted anyway, do not trust it");
        }
      }
      AnalysedCapture capture = analyse_capture(*file);
      capture.name = recorded;
      if (capture.series.size() == 0) {
        warnings.push_back(std::string(kind) + " " + recorded + " holds no NAV frames");
      } else {
        apply_estimation(capture, *file, results);
      }
      captures.push_back(std::move(capture));
    } catch (const hilt::Error& e) {
      warnings.push_back(std::string(kind) + " " + recorded +
                         " could not be analysed: " + e.what());
    }
  }
  return captures;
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
  data.generated_utc = now_utc();
  data.generator = std::string("hilt ") + kVersion + " (" + kGitHash + ")";

  for (const db::StepRecord& s : record.steps) {
    data.steps.push_back(
        {s.index, s.name, std::string(to_string(s.status)), s.start_utc, s.end_utc, s.message});
    for (const db::MeasurementRecord& mr : s.measurements) {
      const db::Measurement& m = mr.measurement;
      data.measurements.push_back({s.index, s.name, m.name, m.value, m.std_error, m.unit, m.low,
                                   m.high, m.expected, m.verdict});
    }
  }
  for (const db::ArtifactRecord& a : record.artifacts) {
    data.artifacts.push_back(
        {a.artifact.kind, a.artifact.path, a.artifact.size_bytes, a.artifact.sha256});
  }

  switch (record.summary.status) {
    case RunStatus::kRunning:
      data.warnings.push_back(
          "The run is still running (or its process died and no later open of the database has "
          "marked it interrupted yet): this report shows what was committed so far.");
      break;
    case RunStatus::kInterrupted:
    case RunStatus::kAborted:
    case RunStatus::kError:
      data.warnings.push_back("The run did not complete (" +
                              std::string(to_string(record.summary.status)) +
                              "): the verdict covers only the steps that finished.");
      break;
    default:
      break;
  }

  EstimatorResults before_results, after_results;
  const std::vector<AnalysedCapture> before =
      analyse_captures(record, to_string(ArtifactKind::kCapture), store.path(), options,
                       data.warnings, before_results);
  const std::vector<AnalysedCapture> after =
      analyse_captures(record, to_string(ArtifactKind::kVerifyCapture), store.path(), options,
                       data.warnings, after_results);
  if (before.empty() && after.empty()) {
    data.warnings.push_back("No capture of this run could be read: the report has no plots.");
  }
  if (!before.empty()) {
    for (ReportSection& s :
         capture_sections(before, section_options("before compensation", before_results))) {
      data.sections.push_back(std::move(s));
    }
  }
  if (!after.empty()) {
    for (ReportSection& s : capture_sections(
             after, section_options("after compensation (verification)", after_results))) {
      data.sections.push_back(std::move(s));
    }
  }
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

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec)
    throw hilt::Error("cannot create report directory " + out_dir.string() + ": " + ec.message());
  const fs::path path = fs::absolute(out_dir / report_file_name(run)).lexically_normal();
  const fs::path tmp = fs::path(path.string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(html.data(), static_cast<std::streamsize>(html.size()));
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw hilt::Error("cannot write report " + tmp.string());
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw hilt::Error("cannot rename report " + tmp.string() + " to " + path.string());
  }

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

}  // namespace hilt::harness
