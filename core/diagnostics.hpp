#pragma once
// Problems found in one input file, collected so that a user sees every problem at once: each as
// "FILE:LINE:COL: message", in file order, then a count. Format-free: the readers of each format
// (procedures/yaml_reader/) feed it positions, and the CLI only ever sees an InputFileError.
#include <compare>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace hilt {

// A position in an input file.
struct SourcePos {
  int line = 0;  // 1-based; 0: not from a file, or no position known
  int column = 0;
  auto operator<=>(const SourcePos&) const = default;
};

struct Problem {
  SourcePos pos;
  std::string message;
};

// An input file that does not validate. what(): every problem, one "FILE:LINE:COL: message" a line
// in file order (problems without a position, "FILE: message", first), then "N problems in FILE".
class InputFileError : public InputError {
 public:
  InputFileError(const std::string& source, std::vector<Problem> problems);
  const std::string& source() const noexcept { return source_; }
  // Each problem as "FILE:LINE:COL: message", in file order (the lines of what() but the count).
  const std::vector<std::string>& problems() const noexcept { return lines_; }

 private:
  InputFileError(const std::string& source, std::vector<std::string> lines);
  std::string source_;
  std::vector<std::string> lines_;
};

// Collects the problems of one input file while it is read; reading carries on after each.
class Diagnostics {
 public:
  explicit Diagnostics(std::string source) : source_(std::move(source)) {}
  void add(SourcePos pos, std::string message);
  bool empty() const noexcept { return problems_.empty(); }
  std::size_t size() const noexcept { return problems_.size(); }
  const std::string& source() const noexcept { return source_; }
  // Throws InputFileError with every problem collected; returns when there is none.
  void throw_if_any() const;

 private:
  std::string source_;
  std::vector<Problem> problems_;
};

}  // namespace hilt
