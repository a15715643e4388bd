#include "harness/report/batch_report.hpp"

#include <algorithm>
#include <sstream>

#include "core/artifact_kind.hpp"
#include "core/error.hpp"
#include "harness/report/atomic_file.hpp"
#include "harness/report/svg_plot.hpp"

namespace hilt::report {

namespace fs = std::filesystem;

namespace {

// The verdict as the tile says it, and its colour class.
std::pair<std::string, std::string> tile(const db::RunSummary& r) {
  switch (r.status) {
    case RunStatus::kPassed:
      return {r.marginal() ? "PASS (marginal)" : "PASS", "pass"};
    case RunStatus::kFailed:
      return {"FAIL", "fail"};
    case RunStatus::kRunning:
      return {"RUNNING", "none"};
    default:
      return {"ABORTED", "abort"};
  }
}

// The run's own report, relative to the batch page (none yet: no link).
std::string report_link(const db::ResultsStore& store, db::RunId run, const fs::path& out_dir) {
  const db::RunRecord record = store.run(run);
  std::string link;
  for (const db::ArtifactRecord& a : record.artifacts)
    if (a.artifact.kind == to_string(ArtifactKind::kReport))
      link = fs::path(a.artifact.path).lexically_relative(fs::absolute(out_dir)).generic_string();
  return link;
}

std::string render(const db::ResultsStore& store, const std::string& batch,
                   const std::vector<db::RunSummary>& runs, const fs::path& out_dir) {
  std::ostringstream h;
  const db::RunSummary& first = runs.front();
  int passed = 0;
  for (const db::RunSummary& r : runs) passed += r.status == RunStatus::kPassed;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>batch "
    << escape_xml(batch.substr(0, 13)) << "</title>\n<style>\n"
    << "body { font-family: sans-serif; margin: 2em; }\n"
    << "table { border-collapse: collapse; } td, th { border: 1px solid #999; padding: 0.4em "
       "0.8em; text-align: left; }\n"
    << ".tile { display: inline-block; min-width: 6em; padding: 0.3em 0.6em; font-size: 1.6em; "
       "font-weight: bold; text-align: center; }\n"
    << ".pass { background: #c8f0c8; color: #0a5a0a; } .fail { background: #f6c6c6; color: "
       "#8a0000; }\n.abort { background: #f8e0a0; color: #6a4a00; } .none { background: #ddd; }\n"
    << "</style></head><body>\n<h1>Batch " << escape_xml(batch) << "</h1>\n<p>"
    << escape_xml(first.procedure_name) << " " << escape_xml(first.procedure_version)
    << " on station " << escape_xml(first.station_name) << ", operator "
    << escape_xml(first.operator_name) << ", started " << escape_xml(first.start_utc) << ": "
    << passed << " of " << runs.size() << " units passed.</p>\n"
    << "<table data-testid=\"batch-table\">\n<tr><th>socket</th><th>unit</th><th>run</th>"
       "<th>verdict</th><th>reason</th><th>report</th></tr>\n";
  for (const db::RunSummary& r : runs) {
    const auto [word, css] = tile(r);
    const std::string link = report_link(store, r.id, out_dir);
    h << "<tr data-socket=\"" << escape_xml(r.socket) << "\"><td>" << escape_xml(r.socket)
      << "</td><td>" << escape_xml(r.unit_serial) << "</td><td>" << r.id
      << "</td><td><span class=\"tile " << css << "\">" << word << "</span></td><td>"
      << escape_xml(r.reason) << "</td><td>"
      << (link.empty()
              ? std::string("-")
              : "<a href=\"" + escape_xml(link) + "\">run " + std::to_string(r.id) + " report</a>")
      << "</td></tr>\n";
  }
  h << "</table>\n</body></html>\n";
  return h.str();
}

}  // namespace

std::string batch_report_file_name(const std::string& batch_uuid) {
  return "batch-" + batch_uuid.substr(0, 13) + "-report.html";
}

fs::path write_batch_report(const db::ResultsStore& store, const std::string& batch_uuid,
                            const fs::path& out_dir) {
  db::HistoryFilter filter;
  filter.batch_uuid = batch_uuid;
  std::vector<db::RunSummary> runs = store.history(filter);
  if (runs.empty())
    throw InputError("no run of batch " + batch_uuid + " in " + store.path().string());
  std::ranges::sort(runs, {}, &db::RunSummary::socket);
  const std::string html = render(store, batch_uuid, runs, out_dir);
  const fs::path path =
      fs::absolute(out_dir / batch_report_file_name(batch_uuid)).lexically_normal();
  write_atomically(path, html, "the batch report");
  return path;
}

}  // namespace hilt::report
