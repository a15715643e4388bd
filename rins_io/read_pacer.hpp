#pragma once
// When to read a byte stream next, from the rate it is arriving at: reading every frame as it
// comes wakes a capture 400 times a second (NAV + IMU at 200 Hz), most of its CPU. The pacer lets
// the kernel gather about `bytes_per_read` between reads instead, never waiting longer than
// `max_wait`. The wait follows the rate measured at each read, so a stream that speeds up (a
// faster-than-real-time simulated unit) is read more often before its buffers fill: the kernel
// holds 4 KiB for a tty, and a read is aimed at a quarter of that.
#include <chrono>
#include <cstddef>

namespace hilt::rins_io {

class ReadPacer {
 public:
  using Clock = std::chrono::steady_clock;

  struct Options {
    std::size_t bytes_per_read = 1024;
    Clock::duration max_wait = std::chrono::milliseconds(50);
  };

  ReadPacer() : ReadPacer(Options{}) {}
  explicit ReadPacer(const Options& options) noexcept : options_(options) {}

  // A read that returned `bytes` (0: it timed out) finished at `at`.
  void on_read(std::size_t bytes, Clock::time_point at) noexcept;
  // The earliest time worth reading again: the last read's end while the rate is unknown (the
  // first read, or the first after a silence).
  Clock::time_point next_read() const noexcept { return next_read_; }
  // Bytes per second measured over the last interval that delivered bytes (0 until known).
  double rate_bytes_per_s() const noexcept { return rate_; }

 private:
  Options options_;
  Clock::time_point last_data_{};
  Clock::time_point next_read_{};
  bool have_data_ = false;
  double rate_ = 0;
};

}  // namespace hilt::rins_io
