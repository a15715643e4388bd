#pragma once
// A page written whole or not at all: to PATH.tmp, then renamed over PATH, so a reader never sees
// half a report.
#include <filesystem>
#include <string_view>

namespace hilt::report {

// Creates the directory; throws hilt::Error naming `what` and the file when it cannot write.
void write_atomically(const std::filesystem::path& path, std::string_view text,
                      std::string_view what);

}  // namespace hilt::report
