#include "harness/cli/terminal/run_output.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "harness/cli/terminal/exit_codes.hpp"
#include "harness/report/measurement_text.hpp"

namespace hilt::terminal {

namespace {

// The table's value: 4 significant digits, as a test engineer reads it (hilt show has them all).
std::string format_value(const procedures::Judged& j) {
  if (j.is_bool && !std::isnan(j.measurement.value))
    return j.measurement.value != 0 ? "true" : "false";
  std::string text = report::format_number(j.measurement.value, 4);
  if (!j.measurement.unit.empty()) text += " " + j.measurement.unit;
  return text;
}

std::string format_limit(const procedures::Judged& j) {
  return report::format_limit(j.measurement.low, j.measurement.high, j.measurement.expected,
                              j.measurement.marginal_low, j.measurement.marginal_high);
}

void print_verdict_line(const procedures::RunResult& result, std::ostream& out) {
  switch (result.status) {
    case RunStatus::kPassed:
      if (const std::vector<std::string> marginal = result.marginal(); !marginal.empty()) {
        out << "PASS (marginal)\n";
        for (const std::string& name : marginal) out << "marginal: " << name << '\n';
        return;
      }
      out << "PASS\n";
      return;
    case RunStatus::kFailed:
      out << "FAIL: " << result.reason << '\n';
      return;
    case RunStatus::kAborted:
      out << "ABORTED: " << result.reason << '\n';
      return;
    case RunStatus::kError:
    case RunStatus::kRunning:
    case RunStatus::kInterrupted:
      break;
  }
  out << "ERROR: " << result.reason << '\n';
}

}  // namespace

int exit_code_for(RunStatus status) noexcept {
  switch (status) {
    case RunStatus::kPassed:
      return kExitOk;
    case RunStatus::kFailed:
      return kExitFail;
    case RunStatus::kAborted:
    case RunStatus::kError:
    case RunStatus::kRunning:
    case RunStatus::kInterrupted:
      break;
  }
  return kExitError;
}

void print_verdict_table(const procedures::RunResult& result, std::ostream& out) {
  std::size_t step_w = 4, name_w = 11, value_w = 5, limit_w = 5;
  for (const procedures::StepResult& s : result.steps)
    for (const procedures::Judged& j : s.measurements) {
      if (j.measurement.verdict == Verdict::kNone) continue;
      step_w = std::max(step_w, s.name.size());
      name_w = std::max(name_w, j.measurement.name.size());
      value_w = std::max(value_w, format_value(j).size());
      limit_w = std::max(limit_w, format_limit(j).size());
    }
  auto row = [&](const std::string& a, const std::string& b, const std::string& c,
                 const std::string& d, const std::string& e) {
    out << std::left << std::setw(static_cast<int>(step_w)) << a << "  "
        << std::setw(static_cast<int>(name_w)) << b << "  " << std::right
        << std::setw(static_cast<int>(value_w)) << c << "  " << std::left
        << std::setw(static_cast<int>(limit_w)) << d << "  " << e << '\n';
  };
  row("step", "measurement", "value", "limit", "verdict");
  for (const procedures::StepResult& s : result.steps) {
    for (const procedures::Judged& j : s.measurements) {
      if (j.measurement.verdict == Verdict::kNone) continue;
      std::string verdict = j.measurement.verdict == Verdict::kPass       ? "pass"
                            : j.measurement.verdict == Verdict::kMarginal ? "marginal"
                                                                          : "FAIL";
      if (!j.note.empty() && j.measurement.verdict == Verdict::kFail)
        verdict += " (" + j.note + ")";
      row(s.name, j.measurement.name, format_value(j), format_limit(j), verdict);
    }
  }
}

void print_run_outcome(const run::RunOutcome& outcome, std::ostream& out) {
  out << "run " << outcome.run << ": " << outcome.procedure << " " << outcome.procedure_version
      << ", unit " << outcome.unit_serial << ", station " << outcome.station << "\n\n";
  print_verdict_table(outcome.result, out);
  out << '\n';
  print_verdict_line(outcome.result, out);
  for (const auto& [kind, path] : outcome.result.artifacts)
    out << to_string(kind) << ": " << path.string() << '\n';
  if (outcome.report) out << "report: " << outcome.report->string() << '\n';
  out << "database: " << outcome.db_path.string() << " (hilt show " << outcome.run << ")\n";
}

}  // namespace hilt::terminal

namespace hilt::terminal {

void print_batch_outcome(const run::BatchOutcome& batch, std::ostream& out) {
  std::size_t serial_w = 4;
  for (const run::RunOutcome& r : batch.runs) serial_w = std::max(serial_w, r.unit_serial.size());
  const run::RunOutcome& first = batch.runs.front();
  out << "batch " << batch.batch_uuid << ": " << batch.runs.size() << " units, " << first.procedure
      << " " << first.procedure_version << ", station " << first.station << "\n\n"
      << std::left << std::setw(8) << "socket" << std::setw(static_cast<int>(serial_w) + 2)
      << "unit" << std::setw(7) << "run"
      << "verdict\n";
  int not_passed = 0;
  for (const run::RunOutcome& r : batch.runs) {
    std::ostringstream verdict;
    print_verdict_line(r.result, verdict);
    std::string line = verdict.str();
    line = line.substr(0, line.find('\n'));
    not_passed += r.result.status != RunStatus::kPassed;
    out << std::left << std::setw(8) << r.socket << std::setw(static_cast<int>(serial_w) + 2)
        << r.unit_serial << std::setw(7) << r.run << line << '\n';
  }
  out << "\nBATCH " << (not_passed == 0 ? "PASS" : "NOT PASSED") << ": "
      << batch.runs.size() - static_cast<std::size_t>(not_passed) << " of " << batch.runs.size()
      << " units passed (hilt history --batch " << batch.batch_uuid << ")\n";
}

}  // namespace hilt::terminal
