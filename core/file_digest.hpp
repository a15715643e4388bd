#pragma once
// A file's size and sha256, as its writer hashed it while writing (a capture) or as read back.
#include <cstdint>
#include <string>

namespace hilt {

struct FileDigest {
  std::uint64_t size_bytes = 0;
  std::string sha256;  // lower-case hex
};

}  // namespace hilt
