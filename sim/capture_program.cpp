#include "sim/capture_program.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::sim {
namespace {

[[noreturn]] void bad(const std::string& field, double value, const std::string& rule) {
  std::ostringstream os;
  os << "capture program: " << field << " = " << value << ": " << rule;
  throw InputError(os.str());
}

void check(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream os;
    os << "must be within [" << lo << ", " << hi << "]";
    bad(field, value, os.str());
  }
}

// Duration of a trapezoidal move from rest to rest.
double move_time(double distance_deg, double rate_dps, double accel_dps2) {
  const double d = std::abs(distance_deg);
  if (d >= rate_dps * rate_dps / accel_dps2) return d / rate_dps + rate_dps / accel_dps2;
  return 2.0 * std::sqrt(d / accel_dps2);
}

}  // namespace

void CaptureProgram::validate() const {
  if (inner_rates_dps.empty()) throw InputError("capture program: inner_rates_dps is empty");
  for (std::size_t i = 0; i < inner_rates_dps.size(); ++i) {
    check("inner_rates_dps[" + std::to_string(i) + "]", inner_rates_dps[i],
          rins_io::kMinInnerRateDps, rins_io::kMaxInnerRateDps);
  }
  check("cycles", cycles, rins_io::kMinInnerCycles, rins_io::kMaxInnerCycles);
  check("outer_rate_dps", outer_rate_dps, rins_io::kMinOuterRateDps, rins_io::kMaxOuterRateDps);
  check("outer_angle_deg", outer_angle_deg, rins_io::kMinOuterAngleDeg, rins_io::kMaxOuterAngleDeg);
  check("rest_before_s", rest_before_s, 0.0, 1e6);
  check("gap_s", gap_s, 0.0, 1e6);
  check("rest_after_s", rest_after_s, 0.0, 1e6);
  if (compensation_s) {
    check("compensation_s[0]", (*compensation_s)[0], -rins_io::kMaxCompensationS,
          rins_io::kMaxCompensationS);
    check("compensation_s[1]", (*compensation_s)[1], -rins_io::kMaxCompensationS,
          rins_io::kMaxCompensationS);
  }
}

double CaptureProgram::duration_s() const {
  double t = rest_before_s + rest_after_s + gap_s * static_cast<double>(inner_rates_dps.size() - 1);
  for (double rate : inner_rates_dps) {
    t += 4.0 * cycles * move_time(360.0, rate, GimbalModel::kInnerAccelDps2);
    t += 2.0 * move_time(outer_angle_deg, outer_rate_dps, GimbalModel::kOuterAccelDps2);
  }
  return t;
}

CaptureSummary run_capture(World& world, const CaptureProgram& program, rins_io::ByteSink& sink,
                           const std::function<void(double, double)>& progress) {
  program.validate();
  const double total = program.duration_s();
  const double t_begin = world.now();
  double next_report = t_begin;
  auto advance = [&](double t) {
    constexpr double kChunkS = 60.0;
    while (world.now() < t - 1e-9) {
      world.advance_to(std::min(t, world.now() + kChunkS), sink);
      if (progress && world.now() >= next_report) {
        progress(world.now() - t_begin, total);
        next_report += kChunkS;
      }
    }
  };
  auto send = [&](const rins_io::Command& command, const char* what) {
    const rins_io::AckResult result = world.command(command);
    if (result != rins_io::AckResult::kOk) {
      throw Error(std::string("capture: the unit refused ") + what + ": " +
                  std::string(rins_io::ack_result_text(result)));
    }
  };

  CaptureSummary summary;
  if (program.compensation_s) {
    send(rins_io::SetCompensation{(*program.compensation_s)[0], (*program.compensation_s)[1]},
         "SET_COMPENSATION");
  }
  advance(world.now() + program.rest_before_s);
  for (std::size_t i = 0; i < program.inner_rates_dps.size(); ++i) {
    if (i > 0) advance(world.now() + program.gap_s);
    const double rate = program.inner_rates_dps[i];
    send(rins_io::SetScheme{static_cast<float>(rate), static_cast<std::uint16_t>(program.cycles),
                            static_cast<float>(program.outer_rate_dps),
                            static_cast<float>(program.outer_angle_deg)},
         "SET_SCHEME");
    const double t_start = world.now();
    send(rins_io::StartScheme{}, "START_SCHEME");
    const double t_end = world.gimbals().scheme_end_s();
    advance(t_end);
    // The scheme ends between two cycles: run to the first cycle boundary after its end.
    advance(std::ceil(t_end / World::kCycleS - 1e-9) * World::kCycleS);
    summary.schemes.push_back({rate, t_start, t_end});
  }
  advance(world.now() + program.rest_after_s);
  if (progress) progress(world.now() - t_begin, total);
  summary.duration_s = world.now() - t_begin;
  summary.cycles = world.cycles();
  return summary;
}

void FileSink::Closer::operator()(std::FILE* f) const noexcept { std::fclose(f); }

FileSink::FileSink(const std::filesystem::path& path) : path_(path) {
  file_.reset(std::fopen(path.c_str(), "wb"));
  if (!file_) {
    throw Error("cannot create capture file " + path.string() + ": " + std::strerror(errno));
  }
  std::setvbuf(file_.get(), nullptr, _IOFBF, 1 << 20);
}

FileSink::~FileSink() = default;

void FileSink::on_bytes(std::span<const std::uint8_t> bytes) {
  if (!file_) throw Error("capture file " + path_.string() + " is closed");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_.get()) != bytes.size()) {
    throw Error("cannot write capture file " + path_.string() + ": " + std::strerror(errno));
  }
  bytes_ += bytes.size();
}

void FileSink::close() {
  if (!file_) return;
  std::FILE* f = file_.release();
  const bool flushed = std::fflush(f) == 0;
  const int saved = errno;
  const bool closed = std::fclose(f) == 0;
  if (!flushed || !closed) {
    throw Error("cannot write capture file " + path_.string() + ": " +
                std::strerror(flushed ? errno : saved));
  }
}

}  // namespace hilt::sim
