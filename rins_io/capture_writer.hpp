#pragma once
// Capture file writer: the received bytes exactly as received (any ICD reader can re-read the
// file), flushed and fsynced at least once per sync interval, with a JSON sidecar (the capture's
// path with extension .json: run.rins -> run.json) that records the link, start time (UTC), byte
// count, sha256 and link statistics (and what the link counted itself, e.g. the Modbus unit
// link's polls, records lost in the unit's FIFO and unit restarts with their byte offsets). The
// sidecar is rewritten atomically at every sync with "complete": false, and a last time by close()
// with "complete": true, so a capture cut short by a crash or power loss still has a consistent
// sidecar up to its last sync.
//
// The bytes are hashed and written on the writer's own thread, in blocks of 256 KiB: the caller
// only copies them (a simulated run produces 130 MB in a few seconds, next to the simulation on
// the other core). A write error shows at the next write, sync or close.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "core/file_digest.hpp"
#include "core/sha256.hpp"
#include "rins_io/byte_sink.hpp"
#include "rins_io/link.hpp"
#include "rins_io/stream_parser.hpp"

namespace hilt::rins_io {

struct CaptureWriterOptions {
  bool overwrite = false;                         // replace an existing file instead of failing
  std::chrono::milliseconds sync_interval{1000};  // at most this long between fsyncs
  std::map<std::string, std::string> extra;  // more top-level sidecar fields (run id, unit, ...)
};

class CaptureWriter final : public ByteSink {
 public:
  // Creates the file; throws InputError if it exists (unless overwrite) or ends in .json, Error if
  // it cannot be created. `link` is the link's description (its spec string).
  CaptureWriter(std::filesystem::path path, std::string link, CaptureWriterOptions options = {});
  ~CaptureWriter() override;  // closes as "aborted" if close() was not called; never throws
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;

  void on_bytes(std::span<const std::uint8_t> bytes) override;
  // An event of the stream for the sidecar's "link_events" (its offset in this file: a writer
  // that joined a stream later is handed events with their offsets moved, CapturePhase).
  void on_link_event(const LinkEvent& event) override { link_report_.events.push_back(event); }
  void write(std::span<const std::uint8_t> bytes);
  // Syncs if the sync interval has passed since the last sync; call it regularly (e.g. after
  // each poll) so that buffered bytes reach the disk even when the link falls silent.
  void tick();
  // Writes out the buffer, fsyncs the file and rewrites the sidecar now.
  void sync();
  // The statistics the sidecar records (the caller's parser has them).
  void set_stats(const LinkStats& stats) { stats_ = stats; }
  // What the link counted itself (Link::counters()): the sidecar's "link_stats".
  void set_link_counters(LinkCounters counters) { link_report_.counters = std::move(counters); }
  // Final sync and sidecar with "complete": true and the reason the capture ended; returns the
  // file's size and sha256, hashed as it was written (nobody needs to read the file to know them).
  FileDigest close(const std::string& end_reason);

  std::uint64_t bytes() const noexcept { return bytes_; }
  const std::filesystem::path& path() const noexcept { return path_; }
  const std::filesystem::path& sidecar_path() const noexcept { return sidecar_path_; }
  static std::filesystem::path sidecar_path_for(const std::filesystem::path& capture);

 private:
  using Block = std::vector<std::uint8_t>;
  // Hands the filled buffer to the writer thread (waiting while kMaxPending blocks are queued).
  void flush_buffer();
  // Waits until the writer thread has written and hashed every block; rethrows its error.
  void drain();
  void write_blocks();  // the writer thread
  void stop_thread() noexcept;
  void write_sidecar(bool complete, const std::string& end_reason);

  std::filesystem::path path_;
  std::filesystem::path sidecar_path_;
  std::string link_;
  CaptureWriterOptions options_;
  int fd_ = -1;
  Block buffer_;  // the caller's, being filled
  std::uint64_t bytes_ = 0;
  Sha256 sha_;  // the writer thread's while it runs; read after drain()
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Block> pending_;  // filled blocks, oldest first
  std::vector<Block> spare_;   // written blocks for reuse (no allocation per block)
  bool writing_ = false, quit_ = false;
  std::exception_ptr error_;
  LinkStats stats_;
  LinkReport link_report_;
  std::string start_utc_;
  std::chrono::system_clock::time_point start_wall_;
  std::chrono::steady_clock::time_point last_sync_;
  bool closed_ = false;
  FileDigest digest_;  // once closed
};

}  // namespace hilt::rins_io
