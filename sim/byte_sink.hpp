#pragma once
// Where the simulated unit's bytes go: a link, a capture file, a buffer in a test.
#include <cstdint>
#include <span>
#include <vector>

namespace hilt::sim {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
};

class VectorSink : public ByteSink {
 public:
  void write(std::span<const std::uint8_t> bytes) override {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
  }
  std::vector<std::uint8_t>& bytes() noexcept { return bytes_; }
  const std::vector<std::uint8_t>& bytes() const noexcept { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Counts and drops (benchmarks, dry runs).
class NullSink : public ByteSink {
 public:
  void write(std::span<const std::uint8_t> bytes) override { bytes_ += bytes.size(); }
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  std::uint64_t bytes_ = 0;
};

}  // namespace hilt::sim
