// libFuzzer target: station files (YAML) through the real reader, station::parse_station. Any
// input either parses into a station whose every part was validated, or is refused with an
// InputError naming FILE:LINE:COL; nothing else may escape (no other exception, crash or hang).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "core/error.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const hilt::station::Station station = hilt::station::parse_station(text, "fuzz.yaml");
    // What a run does next with a valid station: its lock keys (link specs parsed again).
    (void)hilt::station::station_resources(station);
    if (station.id.empty()) {
      std::fprintf(stderr, "a station without an id was accepted\n");
      std::abort();
    }
  } catch (const hilt::InputError& e) {
    if (std::string_view(e.what()).empty()) {
      std::fprintf(stderr, "an InputError without a message\n");
      std::abort();
    }
  }
  return 0;
}
