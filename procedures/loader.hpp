#pragma once
// Loading and validating procedure files (YAML). Validation happens completely before anything
// moves: unknown step types and keys, missing or mistyped fields, values beyond the ICD's ranges
// or the station's limits all give "FILE:LINE:COLUMN: message" (every problem found, one a line).
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "procedures/procedure.hpp"

namespace hilt::procedures {

// The station's limits that a procedure is checked against (filled from the station file).
struct RigLimits {
  // Turntable axes: outer (azimuth), middle (pitch), inner (roll); TT-MB-1 reference values.
  std::array<double, 3> max_rate_dps{400, 300, 500};
  std::array<double, 3> max_accel_dps2{500, 300, 1000};
};

// A procedure file that does not validate. what(): all problems, one "FILE:LINE:COL: ..." a line.
class ProcedureError : public hilt::InputError {
 public:
  ProcedureError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const noexcept { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// Parses and validates `text`; `source` names it in messages (a path, or "built-in:acceptance").
Procedure parse_procedure(std::string_view text, const std::string& source,
                          const RigLimits& limits = {});
// Reads the file (error naming it if unreadable) and parses it.
Procedure load_procedure(const std::filesystem::path& path, const RigLimits& limits = {});

// Procedures compiled into the program: "acceptance", "characterisation", "ci-acceptance".
std::vector<std::string> builtin_procedure_names();
// The text of a built-in procedure; throws InputError listing the names for an unknown one.
std::string_view builtin_procedure_text(std::string_view name);
// A path to an existing file, else a built-in name.
Procedure resolve_procedure(const std::string& path_or_name, const RigLimits& limits = {});

}  // namespace hilt::procedures
