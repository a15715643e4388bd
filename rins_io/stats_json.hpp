#pragma once
// LinkStats as JSON: {"nav": N, "other": N, "crc_errors": N, "bytes_skipped": N, "counter_gaps": N}
// (the "frames" object of `hilt decode --json` and of the capture sidecar).
#include <nlohmann/json.hpp>

#include "rins_io/stream_parser.hpp"

namespace hilt::rins_io {

inline nlohmann::ordered_json frames_json(const LinkStats& s) {
  nlohmann::ordered_json j;
  j["nav"] = s.nav;
  j["other"] = s.other;
  j["crc_errors"] = s.crc_errors;
  j["bytes_skipped"] = s.bytes_skipped;
  j["counter_gaps"] = s.counter_gaps;
  return j;
}

}  // namespace hilt::rins_io
