// libFuzzer target: link specs (a station file's unit link, `hilt capture --link`) through
// rins_io::parse_link_spec. A spec parses, and its canonical text parses again to the same
// canonical text; or it is refused with an InputError.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "core/error.hpp"
#include "rins_io/link_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  hilt::rins_io::LinkSpec spec;
  try {
    spec = hilt::rins_io::parse_link_spec(text);
  } catch (const hilt::InputError&) {
    return 0;
  }
  const std::string canonical = hilt::rins_io::to_string(spec);
  try {
    if (hilt::rins_io::to_string(hilt::rins_io::parse_link_spec(canonical)) != canonical) {
      std::fprintf(stderr, "'%s' does not parse back to itself\n", canonical.c_str());
      std::abort();
    }
  } catch (const hilt::InputError& e) {
    std::fprintf(stderr, "canonical spec '%s' refused: %s\n", canonical.c_str(), e.what());
    std::abort();
  }
  return 0;
}
