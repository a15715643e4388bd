// hilt capture --link SPEC --out FILE [--duration S]: records a unit's byte stream to a capture
// file with its JSON sidecar, with progress on stderr. Ctrl-C (SIGINT), SIGTERM or the end of
// --duration close the file cleanly; a link that is lost ends with an error (exit 2) and a file
// that is complete up to that point.
#include <fmt/format.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "harness/cli/command.hpp"
#include "harness/station/station_lock.hpp"
#include "rins_io/capture_writer.hpp"
#include "rins_io/link_pump.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/read_pacer.hpp"

namespace hilt::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct CaptureOptions {
  std::string link;
  std::string out;
  std::optional<double> duration_s;
  bool force = false;
};

// One line per second on stderr; an updating line when stderr is a terminal.
class Progress {
 public:
  Progress() : tty_(::isatty(STDERR_FILENO) == 1), start_(Clock::now()), last_(start_) {}

  void update(const rins_io::LinkStats& s, std::uint64_t bytes, bool force = false) {
    const auto now = Clock::now();
    const double since_last = std::chrono::duration<double>(now - last_).count();
    if (!force && since_last < 1.0) return;
    const double rate = since_last > 0 ? static_cast<double>(s.nav - last_nav_) / since_last : 0;
    last_ = now;
    last_nav_ = s.nav;
    const std::string line = fmt::format(
        "capture: {:.0f} s, {} NAV frames ({:.1f}/s), {} other, {} CRC errors, {} gaps, {} bytes",
        std::chrono::duration<double>(now - start_).count(), s.nav, rate, s.other, s.crc_errors,
        s.counter_gaps, bytes);
    if (tty_) {
      std::fprintf(stderr, "\r%s\033[K", line.c_str());
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  }
  void end_line() {
    if (tty_) std::fputc('\n', stderr);
  }

 private:
  bool tty_;
  Clock::time_point start_, last_;
  std::uint64_t last_nav_ = 0;
};

struct CaptureEnd {
  std::string reason;
  std::optional<std::string> lost;  // the link's error, when it ended the capture
};

Clock::time_point deadline(const std::optional<double>& duration_s) {
  if (!duration_s) return Clock::time_point::max();
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*duration_s));
}

// Pumps the link into the writer until a signal, the deadline or a lost link, keeping the file's
// statistics and the progress line current. A serial or TCP link is read when about 1 KiB has
// gathered (ReadPacer), not frame by frame; a Modbus link keeps its own polling.
CaptureEnd pump_until_stopped(rins_io::LinkPump& pump, rins_io::CaptureWriter& writer,
                              const rins_io::Link& link, bool byte_stream, Clock::time_point end,
                              const ScopedStopSignals& signals, Progress& progress) {
  constexpr std::chrono::milliseconds kPoll{100};  // bounds the reaction time to Ctrl-C
  rins_io::ReadPacer pacer;
  while (true) {
    if (signals.signal() != 0) return {interrupted_by(signals.signal()), std::nullopt};
    const auto now = Clock::now();
    if (now >= end) return {"duration reached", std::nullopt};
    if (byte_stream && now < pacer.next_read()) {
      std::this_thread::sleep_until(std::min(pacer.next_read(), end));
      continue;
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(end - now);
    try {
      const std::size_t n = pump.poll(std::min(kPoll, left));
      pacer.on_read(n, Clock::now());
    } catch (const rins_io::LinkError& e) {
      return {std::string("link lost: ") + e.what(), e.what()};
    }
    writer.set_stats(pump.stats());
    writer.set_link_counters(link.counters());
    writer.tick();
    progress.update(pump.stats(), writer.bytes());
  }
}

// What arrived before the end is kept: the bytes the kernel still holds are read out (for at most
// 100 ms: a unit that goes on sending must not hold up the end).
void read_out_kernel_buffer(rins_io::LinkPump& pump) {
  try {
    const auto stop = Clock::now() + std::chrono::milliseconds{100};
    while (Clock::now() < stop && pump.poll(std::chrono::milliseconds{1}) > 0) {
    }
  } catch (const rins_io::LinkError&) {  // the link ended too: what was read is kept
  }
}

int run(const CaptureOptions& options) {
  const rins_io::LinkSpec spec = rins_io::parse_link_spec(options.link);
  if (options.duration_s && !(*options.duration_s > 0)) {
    throw InputError("--duration must be > 0 s");
  }
  // The link's own endpoint, keyed as a station's unit link is: a run on a station that names
  // this link holds it, and is not disturbed (docs/turntable.md, "One station, one master").
  const station::StationLock lock = station::StationLock::take({station::link_resource(spec)});
  const std::unique_ptr<rins_io::Link> link = rins_io::open_link(spec);
  rins_io::CaptureWriterOptions writer_options;
  writer_options.overwrite = options.force;
  rins_io::CaptureWriter writer(options.out, link->description(), writer_options);
  // The one pump: the bytes as received and the link's events at their offsets into the file and
  // its sidecar, the frames through the parser for the statistics.
  rins_io::LinkPump pump(link.get());
  pump.add_sink(writer);
  // A second Ctrl-C kills at once (the file is still valid up to its last sync).
  const ScopedStopSignals signals({.second_signal_kills = true});
  Progress progress;
  const bool byte_stream = !std::holds_alternative<rins_io::ModbusSettings>(spec);
  const CaptureEnd ended = pump_until_stopped(pump, writer, *link, byte_stream,
                                              deadline(options.duration_s), signals, progress);
  if (byte_stream && !ended.lost) read_out_kernel_buffer(pump);
  pump.finish();
  writer.set_stats(pump.stats());
  writer.set_link_counters(link->counters());
  writer.close(ended.reason);
  progress.update(pump.stats(), writer.bytes(), true);
  progress.end_line();
  std::fprintf(stderr, "capture: %s: %llu bytes, sidecar %s (%s)\n", options.out.c_str(),
               static_cast<unsigned long long>(writer.bytes()),
               writer.sidecar_path().string().c_str(), ended.reason.c_str());
  if (ended.lost) {
    throw rins_io::LinkError(*ended.lost + "; " + options.out + " is complete up to that point (" +
                             std::to_string(writer.bytes()) + " bytes)");
  }
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto options = std::make_shared<CaptureOptions>();
  sub.add_option("--link", options->link,
                 "serial:/dev/ttyUSB0?baud=460800&parity=none&stop=1&flow=none | tcp:HOST:PORT | "
                 "modbus-tcp:HOST:PORT?unit=1 | modbus-rtu:DEVICE?baud=460800&unit=1")
      ->required();
  sub.add_option("--out", options->out, "capture file (its sidecar is FILE with .json)")
      ->required();
  sub.add_option("--duration", options->duration_s, "seconds to capture (default: until Ctrl-C)");
  sub.add_flag("--force", options->force, "overwrite an existing capture file");
  return [options] { return run(*options); };
}

const RegisterCommand kRegister({"capture",
                                 "Record a unit's serial stream to a capture file and sidecar",
                                 setup});

}  // namespace
}  // namespace hilt::cli
