#pragma once
// Where a stream of bytes goes, exactly as it arrives: the unit's bytes into a capture file and
// the stream parser (hilt), the simulated unit's bytes into a link or a file (sim), the host's
// bytes into the simulated unit. The one interface for all of them.
#include <cstdint>
#include <span>
#include <vector>

namespace hilt::rins_io {

struct LinkEvent;  // link.hpp

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  // The next bytes of the stream, in order. May throw (a full disk, a lost link).
  virtual void on_bytes(std::span<const std::uint8_t> bytes) = 0;
  // Something the link noticed after the bytes delivered so far (Link::report(): the line lost
  // and back, a unit restart). May throw (the run's side: a capture that lost data).
  virtual void on_link_event(const LinkEvent& /*event*/) {}
};

// Keeps every byte (tests, a buffer between two loops).
class VectorSink final : public ByteSink {
 public:
  void on_bytes(std::span<const std::uint8_t> bytes) override {
    bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
  }
  std::vector<std::uint8_t>& bytes() noexcept { return bytes_; }
  const std::vector<std::uint8_t>& bytes() const noexcept { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Counts and drops (benchmarks, dry runs).
class NullSink final : public ByteSink {
 public:
  void on_bytes(std::span<const std::uint8_t> bytes) override { bytes_ += bytes.size(); }
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  std::uint64_t bytes_ = 0;
};

}  // namespace hilt::rins_io
