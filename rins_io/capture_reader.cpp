#include "rins_io/capture_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins_io {
namespace {

class Dispatcher : public FrameHandler {
 public:
  explicit Dispatcher(NavSampleHandler& handler) : handler_(handler) {}
  void on_frame(const RawFrame& frame) override {
    if (frame.id == static_cast<std::uint8_t>(MessageId::kNav) &&
        frame.payload.size() == kNavPayloadBytes) {
      const NavFrame nav = decode_nav(frame.payload.first<kNavPayloadBytes>());
      handler_.on_nav(to_sample(nav, unwrapper_.unwrap(nav.counter)));
    } else {
      handler_.on_other(frame);
    }
  }

 private:
  NavSampleHandler& handler_;
  CounterUnwrapper unwrapper_;
};

struct FdCloser {
  int fd;
  ~FdCloser() {
    if (fd >= 0) ::close(fd);
  }
};

// Checked frames in order, each as its id, payload length and payload: what the parser thread
// hands to the caller's thread.
struct FrameBlock {
  static constexpr std::size_t kBytes = 1 << 18;
  std::vector<std::uint8_t> bytes;
  FrameBlock() { bytes.reserve(kBytes + (1 << 17)); }  // a 64 KiB feed beyond kBytes
};

// Two stages on two threads: the parser thread reads the file in 1 MiB chunks (memory stays
// constant whatever the file's size) and checks the frames (sync, length, CRC); the caller's thread
// decodes them and calls the handler. A fixed set of blocks goes round between the two (no
// allocation per block), so the parser runs at most kBlocks blocks ahead.
class Pipeline final : public FrameHandler {
 public:
  Pipeline(int fd, const std::filesystem::path& path) : fd_(fd), path_(path) {
    for (auto& block : blocks_) free_.push_back(&block);
  }

  // Runs the parser thread and delivers its frames to `dispatcher` on this thread.
  LinkStats run(FrameHandler& dispatcher) {
    std::thread parser_thread([this] { parse_file(); });
    try {
      while (FrameBlock* block = next_full()) {
        deliver(*block, dispatcher);
        give_back(block);
      }
    } catch (...) {
      stop();
      parser_thread.join();
      throw;
    }
    parser_thread.join();
    if (read_error_) std::rethrow_exception(read_error_);
    return stats_;
  }

  // Parser thread: one checked frame into the current block.
  void on_frame(const RawFrame& frame) override {
    std::vector<std::uint8_t>& out = filling_->bytes;
    out.push_back(frame.id);
    out.push_back(static_cast<std::uint8_t>(frame.payload.size()));
    out.insert(out.end(), frame.payload.begin(), frame.payload.end());
  }

 private:
  static constexpr std::size_t kBlocks = 4;

  void parse_file() {
    StreamParser parser(*this);
    try {
      std::vector<std::uint8_t> chunk(1 << 20);
      filling_ = next_free();
      while (filling_ != nullptr) {
        const ssize_t n = ::read(fd_, chunk.data(), chunk.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw Error("error reading " + path_.string() + ": " + std::strerror(errno));
        if (n == 0) break;
        // Whole chunks at a time keep the parser on its fast path; a block holds up to one chunk's
        // frames beyond kBytes.
        for (std::size_t at = 0; at < static_cast<std::size_t>(n) && filling_;) {
          const std::size_t take = std::min<std::size_t>(static_cast<std::size_t>(n) - at, 1 << 16);
          parser.feed(std::span(chunk.data() + at, take));
          at += take;
          if (filling_->bytes.size() >= FrameBlock::kBytes) {
            hand_over(filling_);
            filling_ = next_free();
          }
        }
      }
      if (filling_ != nullptr) parser.finish();
    } catch (...) {
      read_error_ = std::current_exception();
    }
    stats_ = parser.stats();
    if (filling_ != nullptr) hand_over(filling_);
    std::lock_guard lock(mutex_);
    done_ = true;
    changed_.notify_all();
  }

  static void deliver(const FrameBlock& block, FrameHandler& dispatcher) {
    const std::uint8_t* p = block.bytes.data();
    const std::uint8_t* end = p + block.bytes.size();
    while (p < end) {
      const std::size_t length = p[1];
      dispatcher.on_frame(RawFrame{p[0], std::span(p + 2, length)});
      p += 2 + length;
    }
  }

  FrameBlock* next_free() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return stopped_ || !free_.empty(); });
    if (stopped_) return nullptr;
    FrameBlock* block = free_.front();
    free_.pop_front();
    block->bytes.clear();
    return block;
  }

  void hand_over(FrameBlock* block) {
    std::lock_guard lock(mutex_);
    full_.push_back(block);
    changed_.notify_all();
  }

  // Caller's thread: the next block of frames, or nothing at the end of the file.
  FrameBlock* next_full() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return done_ || !full_.empty(); });
    if (full_.empty()) return nullptr;
    FrameBlock* block = full_.front();
    full_.pop_front();
    return block;
  }

  void give_back(FrameBlock* block) {
    std::lock_guard lock(mutex_);
    free_.push_back(block);
    changed_.notify_all();
  }

  // The handler threw: the parser thread stops at its next block.
  void stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
    changed_.notify_all();
  }

  int fd_;
  const std::filesystem::path& path_;
  std::array<FrameBlock, kBlocks> blocks_;
  FrameBlock* filling_ = nullptr;  // parser thread only
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<FrameBlock*> free_, full_;
  bool done_ = false, stopped_ = false;
  std::exception_ptr read_error_;  // written by the parser thread before done_
  LinkStats stats_;                // likewise
};

}  // namespace

LinkStats read_capture(const std::filesystem::path& path, NavSampleHandler& handler) {
  const FdCloser file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) throw Error("cannot open " + path.string() + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) {
    throw Error("cannot stat " + path.string() + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw Error("cannot read " + path.string() + ": Is a directory");
  ::posix_fadvise(file.fd, 0, 0, POSIX_FADV_SEQUENTIAL);
  Dispatcher dispatcher(handler);
  return Pipeline(file.fd, path).run(dispatcher);
}

NavCapture read_nav_capture(const std::filesystem::path& path) {
  struct Collect : NavSampleHandler {
    std::vector<NavSample>* out;
    void on_nav(const NavSample& s) override { out->push_back(s); }
  };
  NavCapture capture;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) capture.samples.reserve(static_cast<std::size_t>(size / 90 + 16));
  Collect collect;
  collect.out = &capture.samples;
  capture.stats = read_capture(path, collect);
  return capture;
}

}  // namespace hilt::rins_io
