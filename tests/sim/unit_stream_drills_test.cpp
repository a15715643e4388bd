// The unit's stream drills (drills 9-11 of docs/turntable.md): the drill filter on the world's real
// bytes, read back through the one stream parser; the line lost and back over a real pty (hilt's
// SerialLink re-opening the --pty-link path) and real loopback TCP (TcpLink reconnecting).
#include "sim/unit_stream_drills.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "core/error.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/serial_link.hpp"
#include "rins_io/stream_parser.hpp"
#include "rins_io/tcp_link.hpp"
#include "sim/unit_stream_server.hpp"
#include "sim/world.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::sim {
namespace {

using namespace std::chrono_literals;
using hilt::testing::eventually;

struct Nav {
  std::uint32_t counter;
  bool valid;
};

struct Frames : rins_io::FrameHandler {
  std::vector<Nav> nav;
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id != 0x01 || f.payload.size() != 84) return;
    const rins_io::NavFrame n = rins_io::decode_nav(f.payload.first<84>());
    nav.push_back({n.counter, (n.status & rins_io::kStatusNavValid) != 0});
  }
};

// `seconds` of the world's stream through the drill filter and the parser.
rins_io::LinkStats drilled(const UnitStreamDrills& drills, double seconds, Frames& frames,
                           std::uint32_t counter_start = 1000) {
  WorldConfig config;
  config.counter_start = counter_start;
  World world(config);
  UnitStreamDrillFilter filter(drills, counter_start, 7);
  rins_io::StreamParser parser(frames);
  rins_io::VectorSink out;
  std::vector<std::uint8_t> bytes;
  const int chunks = static_cast<int>(std::lround(seconds * 10));
  for (int k = 1; k <= chunks; ++k) {  // chunks as the paced loop makes them
    world.advance_to(k * 0.1, out);
    filter.apply(out.bytes(), bytes);
    out.bytes().clear();
    parser.feed(bytes);
    bytes.clear();
  }
  parser.finish();
  return parser.stats();
}

TEST(UnitStreamDrills, WithoutDrillsTheBytesPassUnchanged) {
  WorldConfig config;
  World world(config);
  UnitStreamDrillFilter filter(UnitStreamDrills{}, 0, 7);
  rins_io::VectorSink out;
  world.advance_to(2.0, out);
  std::vector<std::uint8_t> bytes;
  filter.apply(out.bytes(), bytes);
  EXPECT_EQ(bytes, out.bytes());
}

TEST(UnitStreamDrills, RestartSilencesTheUnitThenCountsFromZeroWithNavInvalidWhileAligning) {
  UnitStreamDrills d;
  d.restart_at_s = 3.0;
  d.boot_s = 1.0;
  d.align_s = 0.5;
  Frames f;
  drilled(d, 6.0, f);
  ASSERT_EQ(f.nav.size(), 1200u - 200u);  // 6 s at 200 Hz, less the 1 s boot
  // Before: the world's counter 1000.. valid; the frame of t = 3.0 s is the restart's first.
  EXPECT_EQ(f.nav[598].counter, 1000u + 598);
  EXPECT_TRUE(f.nav[598].valid);
  EXPECT_EQ(f.nav[599].counter, 0u);
  EXPECT_FALSE(f.nav[599].valid);
  EXPECT_FALSE(f.nav[599 + 99].valid);  // 0.5 s of alignment
  EXPECT_TRUE(f.nav[599 + 100].valid);
  EXPECT_EQ(f.nav.back().counter, 1200u - 200 - 599 - 1);
}

TEST(UnitStreamDrills, GarbageBurstIsSkippedAndCountedAndNoFrameIsLost) {
  UnitStreamDrills d;
  d.garbage_at_s = 1.0;
  d.garbage_bytes = 200;
  Frames f;
  const rins_io::LinkStats s = drilled(d, 2.0, f);
  EXPECT_EQ(f.nav.size(), 400u);
  EXPECT_EQ(s.counter_gaps, 0u);
  EXPECT_GE(s.bytes_skipped, 200u);
  EXPECT_GE(s.crc_errors, 1u);  // the false sync words were candidates
}

TEST(UnitStreamDrills, NavInvalidWindowClearsTheValidityBitOnly) {
  UnitStreamDrills d;
  d.nav_invalid_at_s = 1.0;
  d.nav_invalid_s = 0.25;
  Frames f;
  const rins_io::LinkStats s = drilled(d, 2.0, f);
  ASSERT_EQ(f.nav.size(), 400u);
  EXPECT_EQ(s.crc_errors, 0u);
  int invalid = 0;
  for (const Nav& n : f.nav) invalid += n.valid ? 0 : 1;
  EXPECT_EQ(invalid, 50);
  EXPECT_FALSE(f.nav[199].valid);  // the frame ending at 1.0 s
  EXPECT_TRUE(f.nav[198].valid);
}

TEST(UnitStreamDrills, OutOfRangeOptionsNameTheOption) {
  UnitStreamDrills d;
  d.garbage_at_s = 1;
  d.garbage_bytes = 0;
  try {
    d.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--unit-garbage-bytes"), std::string::npos);
  }
}

// Reads `link` until it has delivered `want` bytes or the deadline passes; returns the bytes read.
std::size_t read_for(rins_io::Link& link, UnitStreamServer& server, std::size_t want,
                     std::chrono::steady_clock::duration limit) {
  rins_io::NullSink host;
  std::vector<std::uint8_t> chunk(100, 0x42);
  std::array<std::uint8_t, 4096> buffer{};
  std::size_t got = 0;
  (void)eventually(
      [&] {
        server.send(chunk);
        server.service(host);
        got += link.read_some(buffer, 10ms).size;
        return got >= want;
      },
      std::chrono::duration_cast<std::chrono::milliseconds>(limit), 0ms);
  return got;
}

TEST(UnitStreamLineDrop, PtyComesBackUnderTheSymlinkAndSerialLinkReopensIt) {
  const hilt::testing::TempDir tmp("hilt-line");
  const std::filesystem::path dir = tmp.path();
  UnitStreamOptions o;
  o.pty_symlink = (dir / "usb-RINS_SN1-if00").string();
  UnitStreamServer server(o);
  rins_io::SerialSettings settings;
  settings.device = o.pty_symlink;
  settings.reconnect_s = 5;
  rins_io::SerialLink link(settings);
  ASSERT_GE(read_for(link, server, 1000, 5s), 1000u);
  const std::string first_device = server.description();

  server.set_line_up(false);
  const auto lost_from = std::chrono::steady_clock::now();
  std::array<std::uint8_t, 256> buffer{};
  std::vector<rins_io::LinkEvent> events;
  (void)eventually(
      [&] {
        link.read_some(buffer, 10ms);
        for (rins_io::LinkEvent& e : link.take_events()) events.push_back(std::move(e));
        return !events.empty();
      },
      3s, 0ms);
  const double detect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - lost_from).count();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, rins_io::LinkEventKind::kLinkLost);
  EXPECT_LT(detect_s, 0.5);
  RecordProperty("pty_loss_detected_s", std::to_string(detect_s));
  EXPECT_THROW(link.write(std::vector<std::uint8_t>{1}), rins_io::LinkError);

  server.set_line_up(true);
  EXPECT_GE(read_for(link, server, 1000, 5s), 1000u);
  for (rins_io::LinkEvent& e : link.take_events()) events.push_back(std::move(e));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].kind, rins_io::LinkEventKind::kLinkRestored);
  EXPECT_EQ(link.counters().at(0), (std::pair<std::string, std::uint64_t>{"reconnects", 1}));
  EXPECT_TRUE(std::filesystem::is_symlink(o.pty_symlink));
  EXPECT_EQ(std::filesystem::read_symlink(o.pty_symlink).string(), server.description());
  (void)first_device;
}

TEST(UnitStreamLineDrop, SerialLinkGivesUpAfterItsReconnectWindowNamingTheDevice) {
  const hilt::testing::TempDir tmp("hilt-gone");
  const std::filesystem::path dir = tmp.path();
  UnitStreamOptions o;
  o.pty_symlink = (dir / "unit").string();
  UnitStreamServer server(o);
  rins_io::SerialSettings settings;
  settings.device = o.pty_symlink;
  settings.reconnect_s = 0.3;
  rins_io::SerialLink link(settings);
  server.set_line_up(false);
  std::array<std::uint8_t, 256> buffer{};
  const auto t0 = std::chrono::steady_clock::now();
  try {
    while (std::chrono::steady_clock::now() - t0 < 5s) link.read_some(buffer, 10ms);
    FAIL() << "no LinkError";
  } catch (const rins_io::LinkError& e) {
    EXPECT_NE(std::string(e.what()).find("lost " + o.pty_symlink), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("re-opening it for 0.3 s failed"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
}

TEST(UnitStreamLineDrop, TcpConnectionIsResetThenTheLinkReconnects) {
  UnitStreamOptions o;
  o.transport = UnitStreamOptions::Transport::kTcp;
  UnitStreamServer server(o);
  const std::string spec = server.description();
  auto link = rins_io::open_link(rins_io::parse_link_spec(spec + "?reconnect=5"));
  ASSERT_GE(read_for(*link, server, 1000, 5s), 1000u);
  server.set_line_up(false);
  const auto lost_from = std::chrono::steady_clock::now();
  std::array<std::uint8_t, 256> buffer{};
  std::vector<rins_io::LinkEvent> events;
  (void)eventually(
      [&] {
        link->read_some(buffer, 10ms);
        for (rins_io::LinkEvent& e : link->take_events()) events.push_back(std::move(e));
        return !events.empty();
      },
      3s, 0ms);
  const double detect_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - lost_from).count();
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].kind, rins_io::LinkEventKind::kLinkLost);
  EXPECT_NE(events[0].detail.find("reset"), std::string::npos) << events[0].detail;
  EXPECT_LT(detect_s, 0.5);
  RecordProperty("tcp_reset_detected_s", std::to_string(detect_s));
  server.set_line_up(true);
  EXPECT_GE(read_for(*link, server, 1000, 5s), 1000u);
  for (rins_io::LinkEvent& e : link->take_events()) events.push_back(std::move(e));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].kind, rins_io::LinkEventKind::kLinkRestored);
}

}  // namespace
}  // namespace hilt::sim
