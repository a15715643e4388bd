#pragma once
// Test helper: what a Link delivers, read until a byte count or a time limit, as the link tests
// compare it with what was sent.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rins_io/link.hpp"

namespace hilt::rins_io::testing {

// Reads until `want` bytes arrived or `limit` passed; a LinkError propagates. `times`, if given,
// gets the arrival time of every non-empty read.
inline std::vector<std::uint8_t> read_all(Link& link, std::size_t want,
                                          std::chrono::milliseconds limit,
                                          std::vector<SteadyTime>* times = nullptr) {
  using namespace std::chrono_literals;
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 1500> buf{};
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
    const ReadResult r = link.read_some(buf, 100ms);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.size));
    if (times && r.size > 0) times->push_back(r.received_at);
  }
  return got;
}

}  // namespace hilt::rins_io::testing
