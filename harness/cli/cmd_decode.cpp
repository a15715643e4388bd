// hilt decode FILE [--json | --csv]: link statistics of a capture, or its NAV frames as CSV.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "harness/cli/command.hpp"
#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/stats_json.hpp"

namespace hilt::cli {
namespace {

struct DecodeOptions {
  std::string file;
  bool json = false;
  bool csv = false;
};

// Counts the frames by kind; in CSV mode writes one row per NAV frame to stdout.
class DecodeHandler : public rins_io::NavSampleHandler {
 public:
  explicit DecodeHandler(bool csv) : csv_(csv) {}
  ~DecodeHandler() override { flush(); }

  void on_nav(const rins_io::NavSample& s) override {
    if (nav_ == 0) first_counter_ = s.counter;
    last_counter_ = s.counter;
    ++nav_;
    if (!csv_) return;
    if (nav_ == 1) {
      fmt::format_to(std::back_inserter(out_),
                     "time_s,heading_deg,pitch_deg,roll_deg,vel_east_mps,vel_north_mps,"
                     "vel_up_mps,lat_deg,lon_deg,height_m,inner_deg,outer_deg,counter,status\n");
    }
    // Shortest round-trip form for the doubles: nothing is lost on the way to a spreadsheet.
    fmt::format_to(std::back_inserter(out_), "{:.3f},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                   s.time_s, s.heading_deg, s.pitch_deg, s.roll_deg, s.vel_east_mps,
                   s.vel_north_mps, s.vel_up_mps, s.lat_deg, s.lon_deg, s.height_m, s.inner_deg,
                   s.outer_deg, s.counter, s.status);
    if (out_.size() > (1 << 20)) flush();
  }

  void on_other(const rins_io::RawFrame& frame) override {
    const int expected = rins_io::payload_size(frame.id);
    if (expected < 0) {
      ++unknown_id_;
    } else if (static_cast<std::size_t>(expected) != frame.payload.size()) {
      ++wrong_length_;
    } else if (frame.id == static_cast<std::uint8_t>(rins_io::MessageId::kImu)) {
      ++imu_;
    } else if (frame.id == static_cast<std::uint8_t>(rins_io::MessageId::kAck)) {
      ++ack_;
    } else {
      ++command_;
    }
  }

  void flush() {
    if (out_.size() == 0) return;
    std::fwrite(out_.data(), 1, out_.size(), stdout);
    out_.clear();
  }

  std::uint64_t nav_ = 0, imu_ = 0, ack_ = 0, command_ = 0, unknown_id_ = 0, wrong_length_ = 0;
  std::int64_t first_counter_ = 0, last_counter_ = 0;

 private:
  bool csv_;
  fmt::memory_buffer out_;
};

int run(const DecodeOptions& options) {
  DecodeHandler handler(options.csv);
  const rins_io::LinkStats stats = rins_io::read_capture(options.file, handler);
  handler.flush();
  if (stats.nav + stats.other == 0) {
    throw InputError(options.file + ": no RINS-SER-1 frame found in " +
                     std::to_string(stats.bytes) + " bytes");
  }
  if (options.csv) {
    if (stats.nav == 0) {
      throw InputError(options.file + ": no NAV frame found (" + std::to_string(stats.other) +
                       " other frames)");
    }
    std::fflush(stdout);
    return terminal::kExitOk;
  }
  const double duration_s =
      stats.nav > 0 ? static_cast<double>(handler.last_counter_ - handler.first_counter_ + 1) /
                          rins_io::kNavRateHz
                    : 0.0;
  if (options.json) {
    nlohmann::ordered_json j;
    j["frames"] = rins_io::frames_json(stats);
    j["frames"]["imu"] = handler.imu_;
    j["frames"]["ack"] = handler.ack_;
    j["frames"]["command"] = handler.command_;
    j["frames"]["unknown_id"] = handler.unknown_id_;
    j["frames"]["wrong_length"] = handler.wrong_length_;
    j["file"] = options.file;
    j["bytes"] = stats.bytes;
    if (stats.nav > 0) {
      j["counter_first"] = handler.first_counter_;
      j["counter_last"] = handler.last_counter_;
      j["duration_s"] = duration_s;
    }
    std::cout << j.dump() << '\n';
    return terminal::kExitOk;
  }
  std::cout << fmt::format("file           {} ({} bytes)\n", options.file, stats.bytes);
  if (stats.nav > 0) {
    std::cout << fmt::format("NAV frames     {} (counters {} .. {}, {:.3f} s)\n", stats.nav,
                             handler.first_counter_, handler.last_counter_, duration_s);
  } else {
    std::cout << "NAV frames     0\n";
  }
  std::cout << fmt::format(
      "other frames   {} (IMU {}, ACK {}, commands {}, unknown id {}, wrong length {})\n",
      stats.other, handler.imu_, handler.ack_, handler.command_, handler.unknown_id_,
      handler.wrong_length_);
  std::cout << fmt::format("CRC errors     {}\nbytes skipped  {}\ncounter gaps   {}\n",
                           stats.crc_errors, stats.bytes_skipped, stats.counter_gaps);
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto options = std::make_shared<DecodeOptions>();
  sub.add_option("FILE", options->file, "capture file: raw RINS-SER-1 bytes as received")
      ->required();
  auto* json = sub.add_flag("--json", options->json,
                            "statistics as JSON: {\"frames\": {\"nav\": N, \"other\": N, ...}}");
  auto* csv = sub.add_flag("--csv", options->csv, "one CSV row per NAV frame, with a header");
  json->excludes(csv);
  return [options] { return run(*options); };
}

const RegisterCommand kRegister({"decode",
                                 "Decode a capture file: link statistics (--json) or NAV frames "
                                 "(--csv)",
                                 setup});

}  // namespace
}  // namespace hilt::cli
