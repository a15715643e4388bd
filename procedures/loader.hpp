#pragma once
// Loading and validating procedure files (YAML). Validation happens completely before anything
// moves: unknown step types and keys, missing or mistyped fields, values beyond the ICD's ranges
// or the station's limits, steps out of order. Every problem found is reported at once, one
// "FILE:LINE:COL: message" a line, as a hilt::InputFileError (core/diagnostics.hpp).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.hpp"
#include "procedures/procedure.hpp"
#include "turntable/limits.hpp"

namespace hilt::procedures {

// Parses and validates `text`; `source` names it in messages (a path, or "built-in:acceptance").
// Turntable moves are checked against `limits` (the station's; by default the reference table's).
Procedure parse_procedure(std::string_view text, const std::string& source,
                          const turntable::StationLimits& limits = turntable::tt_mb_1_limits());
// Reads the file (InputError naming it if unreadable) and parses it.
Procedure load_procedure(const std::filesystem::path& path,
                         const turntable::StationLimits& limits = turntable::tt_mb_1_limits());

// Procedures compiled into the program: "acceptance" (1.1), "acceptance-1.0", "characterisation",
// "ci-acceptance".
std::vector<std::string> builtin_procedure_names();
// The text of a built-in procedure; throws InputError listing the names for an unknown one.
std::string_view builtin_procedure_text(std::string_view name);
// A path to an existing file, else a built-in name.
Procedure resolve_procedure(const std::string& path_or_name,
                            const turntable::StationLimits& limits = turntable::tt_mb_1_limits());

}  // namespace hilt::procedures
