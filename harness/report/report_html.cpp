#include "harness/report/report_html.hpp"

#include "harness/report/measurement_text.hpp"

namespace hilt::report {
namespace {

constexpr const char* kStyle = R"css(
body { font-family: sans-serif; margin: 24px; color: #1a1a1a; background: #ffffff; max-width: 1180px; }
h1 { font-size: 22px; margin: 0 0 8px 0; }
h2 { font-size: 17px; margin: 28px 0 8px 0; border-bottom: 2px solid #ccc; padding-bottom: 3px; }
p.explain { margin: 4px 0 10px 0; color: #333; font-size: 13px; max-width: 1100px; }
table { border-collapse: collapse; font-size: 13px; margin-bottom: 8px; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #eef0f3; }
td.num { text-align: right; font-family: monospace; }
td.mono, span.mono { font-family: monospace; word-break: break-all; }
td.pass, span.pass { background: #c8f0c8; color: #0a5a0a; font-weight: bold; }
td.fail, span.fail { background: #f8c8c8; color: #8a0000; font-weight: bold; }
td.marginal { background: #ffe9a8; color: #6a4a00; font-weight: bold; }
td.none { color: #666; }
.banner { display: inline-block; font-size: 20px; font-weight: bold; padding: 6px 18px; margin: 6px 0 10px 0; border-radius: 4px; }
.banner.passed { background: #2e9d3a; color: #fff; }
.banner.failed { background: #c62828; color: #fff; }
.banner.other { background: #e0a000; color: #000; }
.banner.marginal { background: #f9a825; color: #000; margin-left: 8px; }
.marginal-list { color: #6a4a00; font-weight: bold; }
.reason { font-size: 14px; margin-left: 12px; }
.warnings { background: #fff4cc; border: 1px solid #e0c060; padding: 6px 12px; font-size: 13px; }
.plots { display: flex; flex-wrap: wrap; gap: 12px; }
.plots svg { border: 1px solid #ddd; }
.notes { font-size: 12px; color: #555; }
table.trace, table.artifacts { width: 100%; table-layout: fixed; }
table.trace th { width: 190px; }
table.artifacts col.kind { width: 110px; } table.artifacts col.size { width: 110px; } table.artifacts col.sha { width: 520px; }
footer { margin-top: 30px; font-size: 11px; color: #777; }
@media print { body { margin: 0; } svg, tr, .banner { break-inside: avoid; } h2 { break-after: avoid; } }
)css";

std::string esc(const std::string& text) { return escape_xml(text); }

const char* verdict_text(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "PASS";
    case Verdict::kFail:
      return "FAIL";
    case Verdict::kMarginal:
      return "MARGINAL";
    case Verdict::kNone:
      return "data";
  }
  return "data";
}

void trace_row(std::string& out, const char* label, const std::string& value, bool mono = false) {
  out += "<tr><th>";
  out += label;
  out += mono ? "</th><td class=\"mono\">" : "</th><td>";
  out += value.empty() ? "&mdash;" : esc(value);
  out += "</td></tr>\n";
}

void render_banner(std::string& out, const ReportData& data) {
  const std::string& status = data.trace.status;
  const char* cls = status == "passed" ? "passed" : status == "failed" ? "failed" : "other";
  std::string upper;
  for (char c : status.empty() ? std::string("unknown") : status) {
    upper += static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  }
  out += "<div><span class=\"banner ";
  out += cls;
  out += "\">" + esc(upper) + "</span>";
  if (!data.trace.reason.empty())
    out += "<span class=\"reason\">" + esc(data.trace.reason) + "</span>";
  int pass = 0, fail = 0, none = 0;
  std::string marginal;
  for (const ReportMeasurement& r : data.measurements) {
    const Measurement& m = r.measurement;
    (passes(m.verdict) ? pass : m.verdict == Verdict::kFail ? fail : none)++;
    if (m.verdict == Verdict::kMarginal)
      marginal += (marginal.empty() ? "" : ", ") + esc(m.name) + " (" + esc(r.step_name) + ")";
  }
  if (!marginal.empty() && status == "passed")
    out += "<span class=\"banner marginal\">MARGINAL</span>";
  out += "<span class=\"reason\">" + std::to_string(pass) + " limits passed, " +
         std::to_string(fail) + " failed, " + std::to_string(none) +
         " values without limits</span>";
  if (!marginal.empty()) out += "<div class=\"marginal-list\">marginal: " + marginal + "</div>";
  out += "</div>\n";
}

void render_traceability(std::string& out, const ReportData& data) {
  const ReportTraceability& t = data.trace;
  out += "<h2 id=\"traceability\">Traceability</h2>\n<table class=\"trace\">\n";
  trace_row(out, "Run", t.run_id);
  trace_row(out, "Status", t.status + (t.reason.empty() ? "" : " (" + t.reason + ")"));
  trace_row(out, "Unit serial number", t.unit_serial);
  trace_row(out, "Unit model", t.unit_model);
  trace_row(out, "Station", t.station_name);
  trace_row(out, "Station description", t.station_description);
  trace_row(out, "Station config sha256", t.station_config_sha256, true);
  trace_row(out, "Procedure",
            t.procedure_name + (t.procedure_version.empty() ? "" : " v" + t.procedure_version));
  trace_row(out, "Procedure sha256", t.procedure_sha256, true);
  trace_row(out, "Software", t.software_version);
  trace_row(out, "Git hash", t.git_hash, true);
  trace_row(out, "Host", t.host);
  trace_row(out, "Operator", t.operator_name);
  trace_row(out, "Start (UTC)", t.start_utc);
  trace_row(out, "End (UTC)", t.end_utc);
  out += "</table>\n";
}

void render_artifacts(std::string& out, const ReportData& data) {
  out += "<h2 id=\"artifacts\">Artifacts</h2>\n";
  if (data.artifacts.empty()) {
    out += "<p class=\"notes\">No artifacts recorded.</p>\n";
    return;
  }
  out +=
      "<table class=\"artifacts\"><colgroup><col class=\"kind\"><col><col class=\"size\">"
      "<col class=\"sha\"></colgroup>\n<tr><th>kind</th><th>path</th><th>size (bytes)</th>"
      "<th>sha256</th></tr>\n";
  for (const ReportArtifact& a : data.artifacts) {
    out += "<tr><td>" + esc(a.kind) + "</td><td class=\"mono\">" + esc(a.path) +
           "</td><td class=\"num\">" + std::to_string(a.size_bytes) + "</td><td class=\"mono\">" +
           (a.sha256.empty() ? std::string("&mdash;") : esc(a.sha256)) + "</td></tr>\n";
  }
  out += "</table>\n";
}

void render_measurements(std::string& out, const ReportData& data) {
  out += "<h2 id=\"measurements\">Measurements and limits</h2>\n";
  if (data.measurements.empty()) {
    out += "<p class=\"notes\">No measurements recorded.</p>\n";
    return;
  }
  out +=
      "<table><tr><th>step</th><th>measurement</th><th>value</th><th>unit</th><th>limits</th>"
      "<th>verdict</th></tr>\n";
  for (const ReportMeasurement& r : data.measurements) {
    const Measurement& m = r.measurement;
    out += "<tr><td>" + std::to_string(r.step_index) + " " + esc(r.step_name) + "</td><td>" +
           esc(m.name) + "</td><td class=\"num\">" + esc(format_value(m)) + "</td><td>" +
           esc(m.unit) + "</td><td class=\"num\">" + esc(format_limits(m)) + "</td><td class=\"" +
           std::string(to_string(m.verdict)) + "\">" + verdict_text(m.verdict) + "</td></tr>\n";
  }
  out += "</table>\n";
}

void render_steps(std::string& out, const ReportData& data) {
  out += "<h2 id=\"steps\">Steps</h2>\n";
  if (data.steps.empty()) {
    out += "<p class=\"notes\">No steps recorded.</p>\n";
    return;
  }
  out +=
      "<table><tr><th>#</th><th>step</th><th>status</th><th>start (UTC)</th><th>end (UTC)</th>"
      "<th>message</th></tr>\n";
  for (const ReportStep& s : data.steps) {
    const char* cls = s.status == "passed" ? "pass" : s.status == "failed" ? "fail" : "none";
    out += "<tr><td class=\"num\">" + std::to_string(s.index) + "</td><td>" + esc(s.name) +
           "</td><td class=\"" + cls + "\">" + esc(s.status) + "</td><td>" + esc(s.start_utc) +
           "</td><td>" + esc(s.end_utc) + "</td><td>" + esc(s.message) + "</td></tr>\n";
  }
  out += "</table>\n";
}

void render_section(std::string& out, const ReportSection& section) {
  out += "<h2>" + esc(section.title) + "</h2>\n";
  if (!section.text.empty()) out += "<p class=\"explain\">" + esc(section.text) + "</p>\n";
  if (!section.plots.empty()) {
    out += "<div class=\"plots\">\n";
    for (const Plot& plot : section.plots) out += render_svg(plot) + "\n";
    out += "</div>\n";
  }
  for (const std::string& note : section.notes) {
    out += "<p class=\"notes\">" + esc(note) + "</p>\n";
  }
}

}  // namespace

std::string format_limits(const Measurement& m) {
  return report::format_limit(m.low, m.high, m.expected, m.marginal_low, m.marginal_high);
}

std::string format_value(const Measurement& m) {
  if (m.expected) {
    if (m.value == 1) return "true";
    if (m.value == 0) return "false";
  }
  std::string text = report::format_number(m.value, 6);
  if (m.std_error) text += " \u00b1 " + report::format_number(*m.std_error, 2);
  return text;
}

std::string render_report_html(const ReportData& data) {
  std::string out;
  out.reserve(64 * 1024);
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<title>" + esc(data.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  out += "<h1>" + esc(data.title) + "</h1>\n";
  render_banner(out, data);
  if (!data.warnings.empty()) {
    out += "<div class=\"warnings\"><b>Warnings</b><ul>\n";
    for (const std::string& w : data.warnings) out += "<li>" + esc(w) + "</li>\n";
    out += "</ul></div>\n";
  }
  render_traceability(out, data);
  render_measurements(out, data);
  for (const ReportSection& section : data.sections) render_section(out, section);
  render_steps(out, data);
  render_artifacts(out, data);
  out += "<footer>Generated " + esc(data.generated_utc) + " by " + esc(data.generator) +
         ". Self-contained: no scripts, no external resources.</footer>\n";
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace hilt::report
