#pragma once
// A capture phase's raw bytes, written exactly as received (any tool re-reads it with the one
// stream parser), flushed to the disk at least once a second of wall time so a killed run keeps its
// data.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>

namespace hilt::procedures {

class CaptureFile {
 public:
  // Creates the file (its directory too); refuses to overwrite an existing one.
  explicit CaptureFile(std::filesystem::path path);
  ~CaptureFile();  // closes (and syncs) if still open; never throws
  CaptureFile(const CaptureFile&) = delete;
  CaptureFile& operator=(const CaptureFile&) = delete;

  void write(std::span<const std::uint8_t> bytes);
  // Flushes, fsyncs and closes; throws hilt::Error naming the file on a write error.
  void close();

  const std::filesystem::path& path() const noexcept { return path_; }
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  void sync();
  struct FileCloser {
    void operator()(std::FILE* f) const noexcept { std::fclose(f); }
  };
  std::filesystem::path path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::uint64_t bytes_ = 0;
  std::chrono::steady_clock::time_point last_sync_;
};

}  // namespace hilt::procedures
