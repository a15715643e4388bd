#pragma once
// Text helpers for tests that look into what hilt writes (HTML, SVG, logs).
#include <cstddef>
#include <string>

namespace hilt::testing {

// How many times `what` occurs in `text` (overlapping occurrences count).
inline std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1))
    ++n;
  return n;
}

}  // namespace hilt::testing
