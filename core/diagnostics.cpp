#include "core/diagnostics.hpp"

#include <algorithm>

namespace hilt {
namespace {

std::vector<std::string> sorted_lines(const std::string& source, std::vector<Problem> problems) {
  // Stable: problems at one position keep the order they were found in.
  std::stable_sort(problems.begin(), problems.end(),
                   [](const Problem& a, const Problem& b) { return a.pos < b.pos; });
  std::vector<std::string> lines;
  lines.reserve(problems.size());
  for (const Problem& p : problems) {
    if (p.pos.line > 0)
      lines.push_back(source + ':' + std::to_string(p.pos.line) + ':' +
                      std::to_string(p.pos.column) + ": " + p.message);
    else
      lines.push_back(source + ": " + p.message);
  }
  return lines;
}

std::string report(const std::string& source, const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& line : lines) out += line + '\n';
  out += std::to_string(lines.size()) + (lines.size() == 1 ? " problem in " : " problems in ") +
         source;
  return out;
}

}  // namespace

InputFileError::InputFileError(const std::string& source, std::vector<Problem> problems)
    : InputFileError(source, sorted_lines(source, std::move(problems))) {}

InputFileError::InputFileError(const std::string& source, std::vector<std::string> lines)
    : InputError(report(source, lines)), source_(source), lines_(std::move(lines)) {}

void Diagnostics::add(SourcePos pos, std::string message) {
  problems_.push_back({pos, std::move(message)});
}

void Diagnostics::throw_if_any() const {
  if (!problems_.empty()) throw InputFileError(source_, problems_);
}

}  // namespace hilt
