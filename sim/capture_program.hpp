#pragma once
// A capture at full speed with no link: the world at rest, then the unit's rotation scheme once
// per listed inner rate, in sequence with rest periods between, driven through the same command
// bytes a host would send (SET_COMPENSATION, SET_SCHEME, START_SCHEME); every byte the unit sends
// (NAV frames, IMU frames if enabled, ACKs) goes to the sink.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "rins_io/byte_sink.hpp"
#include "sim/world.hpp"

namespace hilt::sim {

struct CaptureProgram {
  std::vector<double> inner_rates_dps{1.0, 6.0, 12.0};
  int cycles = 4;
  double outer_rate_dps = 30.0;
  double outer_angle_deg = 180.0;
  double rest_before_s = 10.0;  // at rest before the first scheme
  double gap_s = 5.0;           // at rest between schemes
  double rest_after_s = 10.0;   // at rest after the last scheme
  // SET_COMPENSATION sent before the first scheme when set: encoder delay, accelerometer delay.
  std::optional<std::array<double, 2>> compensation_s;

  // Throws hilt::InputError naming the field (ranges of ICD SET_SCHEME).
  void validate() const;
  // Rig time of the whole program (schemes with their accelerations, rests).
  double duration_s() const;
};

struct SchemeRun {
  double inner_rate_dps;
  double t_start_s;
  double t_end_s;
};

struct CaptureSummary {
  double duration_s = 0;
  std::uint64_t cycles = 0;
  std::vector<SchemeRun> schemes;
};

// progress(t_now_s, t_total_s) is called about every 60 s of rig time when given.
CaptureSummary run_capture(World& world, const CaptureProgram& program, rins_io::ByteSink& sink,
                           const std::function<void(double, double)>& progress = {});

// A capture file: buffered, throws hilt::Error naming the file on any write error.
class FileSink final : public rins_io::ByteSink {
 public:
  explicit FileSink(const std::filesystem::path& path);
  ~FileSink() override;
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  void on_bytes(std::span<const std::uint8_t> bytes) override;
  void close();  // flushes and closes; throws on error (the destructor does not throw)
  std::uint64_t bytes() const noexcept { return bytes_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const noexcept;
  };
  std::filesystem::path path_;
  std::unique_ptr<std::FILE, Closer> file_;
  std::uint64_t bytes_ = 0;
};

}  // namespace hilt::sim
