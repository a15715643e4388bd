#pragma once
// The run report: ReportData built from the results database (run, steps, measurements,
// artifacts) and from re-analysing the run's capture artifacts, rendered to one self-contained
// HTML file that is itself recorded as an artifact of the run. Written at the end of every
// `hilt run` and on demand by `hilt report RUN`.
#include <filesystem>
#include <string>
#include <string_view>

#include "core/artifact_kind.hpp"
#include "db/results_store.hpp"
#include "estimation/analysis.hpp"
#include "harness/report/report_data.hpp"

namespace hilt::report {

struct ReportOptions {
  // Relative artifact paths are looked up against this directory (empty: the current one), then
  // against the database file's directory.
  std::filesystem::path artifact_base_dir;
  // Check each capture's sha256 against the recorded one before plotting (a changed file becomes
  // a warning). It reads each file once more (about 0.1 s per 100 MB, on a second thread while the
  // capture is parsed).
  bool verify_capture_hashes = true;
  // Record the written report as a `report` artifact of the run (write_run_report only). A caller
  // that records it itself sets this to false, so the run does not list it twice.
  bool record_artifact = true;
  // Analyses of capture files at hand (a run's own, kept by its estimate steps): taken instead of
  // reading those files again.
  estimation::AnalysedCaptures* analysed = nullptr;
};

// Everything the page shows for `run`. A missing, changed or unreadable capture becomes a warning
// on the page, not an error. Throws db::RunNotFound for an unknown run.
ReportData build_run_report(const db::ResultsStore& store, db::RunId run,
                            const ReportOptions& options = {});

// "run-<id>-report.html".
std::string report_file_name(db::RunId run);

// Where `hilt report` writes when no --out is given: the directory of the run's first capture
// that exists, else the current directory.
std::filesystem::path default_report_dir(const db::ResultsStore& store, db::RunId run,
                                         const ReportOptions& options = {});

// Writes out_dir/run-<id>-report.html (created with its directory; written to a temporary file
// and renamed, so a half-written report never appears), records it as a `report` artifact with its
// size and sha256 (unless options.record_artifact is false, and not again when the newest record
// of that path has the same hash) and returns its absolute path. Throws db::RunNotFound for an
// unknown run and hilt::Error naming the file when it cannot be written.
std::filesystem::path write_run_report(db::ResultsStore& store, db::RunId run,
                                       const std::filesystem::path& out_dir,
                                       const ReportOptions& options = {});

// The report every run ends with, whichever face started it (`hilt run`, `hilt serve`):
// write_run_report with the default options and the run's own analyses (a run::ReportWriter).
std::filesystem::path write_end_of_run_report(db::ResultsStore& store, db::RunId run,
                                              const std::filesystem::path& out_dir,
                                              estimation::AnalysedCaptures& analysed);

}  // namespace hilt::report
