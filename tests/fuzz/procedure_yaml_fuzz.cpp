// libFuzzer target: procedure files (YAML) through the real loader, procedures::parse_procedure
// (validation against the reference table's limits included). Any input parses or is refused
// with an InputError; nothing else may escape.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "core/error.hpp"
#include "procedures/loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const hilt::procedures::Procedure p = hilt::procedures::parse_procedure(text, "fuzz.yaml");
    if (p.steps.empty()) {
      std::fprintf(stderr, "a procedure without steps was accepted\n");
      std::abort();
    }
  } catch (const hilt::InputError& e) {
    if (std::string_view(e.what()).empty()) std::abort();
  }
  return 0;
}
