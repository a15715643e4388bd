// SerialLink over a real pseudo-terminal pair, opened at 460800 baud like a unit's RS-422 port.
#include "rins_io/serial_link.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include "pty_pair.hpp"
#include "read_all.hpp"
#include "rins_io/codec.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
using testing::PtyPair;
using testing::read_all;

SerialSettings settings_for(const PtyPair& pty) {
  SerialSettings s;
  s.device = pty.slave_path();
  s.baud = 460800;
  return s;
}

std::vector<std::uint8_t> nav_frames(int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) {
    encode(NavFrame{.counter = static_cast<std::uint32_t>(i), .heading_deg = i * 0.5}, out);
  }
  return out;
}

TEST(SerialLink, FramesWrittenOnTheMasterArriveCompleteAndByteIdentical) {
  PtyPair pty;
  SerialLink link(settings_for(pty));
  EXPECT_EQ(link.description(),
            "serial:" + pty.slave_path() + "?baud=460800&parity=none&stop=1&flow=none");
  const auto frames = nav_frames(2000);  // 180 kB
  const auto before = std::chrono::steady_clock::now();
  std::thread writer([&] {
    for (std::size_t at = 0; at < frames.size(); at += 777) {
      pty.write(std::span(frames).subspan(at, std::min<std::size_t>(777, frames.size() - at)));
    }
  });
  std::vector<SteadyTime> times;
  const auto got = read_all(link, frames.size(), 10s, &times);
  writer.join();
  const auto after = std::chrono::steady_clock::now();
  ASSERT_EQ(got.size(), frames.size());
  EXPECT_TRUE(got == frames);
  ASSERT_FALSE(times.empty());
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  EXPECT_GE(times.front(), before);  // reception times are the steady clock's
  EXPECT_LE(times.back(), after);
}

TEST(SerialLink, WriteReachesTheMaster) {
  PtyPair pty;
  SerialLink link(settings_for(pty));
  const auto frame = encode_frame(SetScheme{12.0f, 2, 30.0f, 180.0f});
  link.write(frame);
  EXPECT_EQ(pty.read(frame.size(), 2s), frame);
}

TEST(SerialLink, ReadTimesOutWithNoBytes) {
  PtyPair pty;
  SerialLink link(settings_for(pty));
  std::array<std::uint8_t, 64> buf{};
  const auto start = std::chrono::steady_clock::now();
  const ReadResult r = link.read_some(buf, 150ms);
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(r.size, 0u);
  EXPECT_GE(waited, 140ms);
  EXPECT_LT(waited, 1000ms);
}

TEST(SerialLink, MissingDeviceNamesItAndTheReason) {
  const std::string device = "/dev/ttyUSB9";
  if (std::filesystem::exists(device)) GTEST_SKIP() << device << " exists here";
  SerialSettings s;
  s.device = device;
  try {
    SerialLink link(s);
    FAIL() << "opened " << device;
  } catch (const LinkError& e) {
    EXPECT_STREQ(e.what(), "cannot open /dev/ttyUSB9: No such file or directory");
  }
}

TEST(SerialLink, SecondOpenOfTheSameDeviceIsBusy) {
  PtyPair pty;
  SerialLink first(settings_for(pty));
  try {
    SerialLink second(settings_for(pty));
    FAIL() << "opened twice";
  } catch (const LinkError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("cannot open " + pty.slave_path() + ": ", 0), 0u) << what;
    EXPECT_NE(what.find("busy"), std::string::npos) << what;
  }
}

TEST(SerialLink, VanishedDeviceGivesAllBytesThenAClearError) {
  PtyPair pty;
  SerialSettings settings = settings_for(pty);
  settings.reconnect_s = 0;  // no re-opening (tests/sim/unit_stream_drills_test.cpp has that)
  SerialLink link(settings);
  const auto frames = nav_frames(50);
  pty.write(frames);
  const auto got = read_all(link, frames.size(), 5s);
  EXPECT_TRUE(got == frames);
  pty.close_master();  // the adapter is unplugged
  std::array<std::uint8_t, 64> buf{};
  const auto start = std::chrono::steady_clock::now();
  try {
    for (int i = 0; i < 50; ++i) link.read_some(buf, 100ms);
    FAIL() << "no error after the device vanished";
  } catch (const LinkError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("lost " + pty.slave_path() + ": ", 0), 0u) << what;
    EXPECT_NE(what.find("device disconnected"), std::string::npos) << what;
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  link.close();
  link.close();  // idempotent
  EXPECT_THROW(link.read_some(buf, 10ms), LinkError);
}

TEST(SerialLink, OpensThroughALinkSpec) {
  PtyPair pty;
  const auto link = open_link(parse_link_spec("serial:" + pty.slave_path() + "?baud=921600"));
  const auto frame = encode_frame(Ack{0x11, AckResult::kOk});
  pty.write(frame);
  EXPECT_EQ(read_all(*link, frame.size(), 2s), frame);
}

}  // namespace
}  // namespace hilt::rins_io
