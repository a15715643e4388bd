#pragma once
// Reads a capture file (the raw bytes as received) through the one stream parser.
#include <filesystem>
#include <vector>

#include "rins_io/nav_sample.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::rins_io {

class NavSampleHandler {
 public:
  virtual ~NavSampleHandler() = default;
  virtual void on_nav(const NavSample& sample) = 0;
  virtual void on_other(const RawFrame&) {}
};

// Streams every valid frame of the file to `handler`; returns the link statistics.
// Throws hilt::Error naming the file if it cannot be opened or read.
LinkStats read_capture(const std::filesystem::path& path, NavSampleHandler& handler);

struct NavCapture {
  std::vector<NavSample> samples;
  LinkStats stats;
};
NavCapture read_nav_capture(const std::filesystem::path& path);

}  // namespace hilt::rins_io
