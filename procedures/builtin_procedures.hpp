#pragma once
// Procedure files compiled into the program (procedures/files/*.yaml, embedded at build time), so
// `hilt run` works from any directory and records the exact text it ran.
#include <string_view>
#include <vector>

namespace hilt::procedures {

struct BuiltinProcedure {
  std::string_view name;  // the file name without .yaml
  std::string_view text;
};

const std::vector<BuiltinProcedure>& builtin_procedures();

}  // namespace hilt::procedures
