#pragma once
// The page's static files (harness/panel/assets/), compiled into the binary by CMake: nothing is
// fetched from anywhere else and nothing needs a JavaScript build.
#include <string_view>

namespace hilt::panel {

struct Asset {
  std::string_view path;          // "/", "/panel.js", ...
  std::string_view content_type;  // "text/html; charset=utf-8", ...
  std::string_view body;
};

// The asset served at `path`, or nullptr.
const Asset* find_asset(std::string_view path) noexcept;

}  // namespace hilt::panel
