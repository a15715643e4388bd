#include "rins_io/capture_reader.hpp"

#include <cerrno>
#include <cstdio>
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

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};

}  // namespace

LinkStats read_capture(const std::filesystem::path& path, NavSampleHandler& handler) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw Error("cannot open " + path.string() + ": " + std::strerror(errno));
  Dispatcher dispatcher(handler);
  StreamParser parser(dispatcher);
  std::vector<std::uint8_t> chunk(1 << 20);
  while (true) {
    const std::size_t n = std::fread(chunk.data(), 1, chunk.size(), file.get());
    if (n > 0) parser.feed(std::span(chunk.data(), n));
    if (n < chunk.size()) {
      if (std::ferror(file.get())) {
        throw Error("error reading " + path.string() + ": " + std::strerror(errno));
      }
      break;
    }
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
