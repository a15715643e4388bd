#include "rins_io/capture_reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins {
namespace {

class Dispatcher : public FrameHandler {
 public:
  explicit Dispatcher(NavSampleHandler& handler) : handler_(handler) {}
  void on_frame(const RawFrame& frame) override {
    if (frame.id == static_cast<std::uint8_t>(MessageId::kNav) && frame.payload.size() == 84) {
      const NavFrame nav = decode_nav(frame.payload.first<84>());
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

struct Unmapper {
  void* data;
  std::size_t size;
  ~Unmapper() {
    if (data != MAP_FAILED) ::munmap(data, size);
  }
};

// Fallback for what cannot be mapped (pipes, character devices): read in 1 MiB chunks.
void read_stream(int fd, const std::filesystem::path& path, StreamParser& parser) {
  std::vector<std::uint8_t> chunk(1 << 20);
  while (true) {
    const ssize_t n = ::read(fd, chunk.data(), chunk.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error("error reading " + path.string() + ": " + std::strerror(errno));
    }
    if (n == 0) return;
    parser.feed(std::span(chunk.data(), static_cast<std::size_t>(n)));
  }
}

}  // namespace

LinkStats read_capture(const std::filesystem::path& path, NavSampleHandler& handler) {
  const FdCloser file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) throw Error("cannot open " + path.string() + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) {
    throw Error("cannot stat " + path.string() + ": " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw Error("cannot read " + path.string() + ": Is a directory");
  Dispatcher dispatcher(handler);
  StreamParser parser(dispatcher);
  const auto size = static_cast<std::size_t>(st.st_size);
  // A regular file is mapped and parsed in place: no copy, the parser's fast path reads it
  // directly.
  void* data = S_ISREG(st.st_mode) && size > 0
                   ? ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, file.fd, 0)
                   : MAP_FAILED;
  if (data != MAP_FAILED) {
    const Unmapper unmap{data, size};
    ::madvise(data, size, MADV_SEQUENTIAL);
    parser.feed(std::span(static_cast<const std::uint8_t*>(data), size));
  } else {
    read_stream(file.fd, path, parser);
  }
  parser.finish();
  return parser.stats();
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

}  // namespace hilt::rins
