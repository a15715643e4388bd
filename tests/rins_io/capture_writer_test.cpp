#include "rins_io/capture_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/sha256.hpp"
#include "pty_pair.hpp"
#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/link_pump.hpp"
#include "rins_io/serial_link.hpp"
#include "tests/support/eventually.hpp"
#include "tests/support/file_contents.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using hilt::testing::read_bytes;
using hilt::testing::read_json;

class CaptureWriterTest : public ::testing::Test {
 protected:
  hilt::testing::TempDir tmp_{"hilt-capture-writer-test"};
  const fs::path dir_ = tmp_.path();
};

std::vector<std::uint8_t> nav_frames(int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) encode(NavFrame{.counter = static_cast<std::uint32_t>(i)}, out);
  return out;
}

TEST_F(CaptureWriterTest, WritesBytesExactlyAndASidecarThatDescribesThem) {
  const fs::path file = dir_ / "run.rins";
  auto bytes = nav_frames(1000);
  bytes.insert(bytes.begin(), {0x01, 0xAA, 0x02});  // garbage is kept too: bytes as received
  const std::string link = "serial:/dev/ttyUSB0?baud=460800&parity=none&stop=1&flow=none";
  FileDigest digest;
  {
    CaptureWriter writer(file, link, {.extra = {{"unit", "SN-0042"}}});
    EXPECT_EQ(writer.sidecar_path(), dir_ / "run.json");
    for (std::size_t at = 0; at < bytes.size(); at += 333) {
      writer.write(std::span(bytes).subspan(at, std::min<std::size_t>(333, bytes.size() - at)));
    }
    writer.set_stats(LinkStats{.nav = 1000, .bytes_skipped = 3, .bytes = bytes.size()});
    digest = writer.close("duration reached");
    EXPECT_EQ(writer.bytes(), bytes.size());
    EXPECT_EQ(writer.close("again").sha256, digest.sha256);  // closed once: the same answer
  }
  // Hashed while written: the file read back gives the same sha256 (core/sha256).
  EXPECT_EQ(digest.size_bytes, bytes.size());
  EXPECT_EQ(digest.sha256, sha256_file_hex(file));
  EXPECT_EQ(digest.sha256, sha256_hex(std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                                       bytes.size())));
  EXPECT_TRUE(read_bytes(file) == bytes);
  const auto j = read_json(dir_ / "run.json");
  EXPECT_EQ(j.at("bytes").get<std::size_t>(), bytes.size());
  EXPECT_EQ(j.at("sha256").get<std::string>(), sha256_file_hex(file));
  EXPECT_EQ(j.at("complete").get<bool>(), true);
  EXPECT_EQ(j.at("end_reason").get<std::string>(), "duration reached");
  EXPECT_EQ(j.at("file").get<std::string>(), "run.rins");
  EXPECT_EQ(j.at("unit").get<std::string>(), "SN-0042");
  EXPECT_EQ(j.at("link").at("type"), "serial");
  EXPECT_EQ(j.at("link").at("device"), "/dev/ttyUSB0");
  EXPECT_EQ(j.at("link").at("baud"), 460800);
  EXPECT_EQ(j.at("link").at("parity"), "none");
  EXPECT_EQ(j.at("link").at("stop_bits"), 1);
  EXPECT_EQ(j.at("link").at("spec"), link);
  EXPECT_EQ(j.at("stats").at("frames").at("nav"), 1000);
  EXPECT_EQ(j.at("stats").at("frames").at("bytes_skipped"), 3);
  // gtest's POSIX regex, not std::regex: GCC 12's <regex> trips -Wmaybe-uninitialized under asan.
  EXPECT_THAT(j.at("start_utc").get<std::string>(),
              ::testing::MatchesRegex(
                  R"([0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}\.[0-9]{3}Z)"));
  EXPECT_FALSE(fs::exists(dir_ / "run.json.tmp"));
}

TEST_F(CaptureWriterTest, SyncPutsBytesOnDiskAndUpdatesTheSidecarWhileRunning) {
  const fs::path file = dir_ / "live.rins";
  CaptureWriterOptions options;
  options.sync_interval = 50ms;
  CaptureWriter writer(file, "tcp:127.0.0.1:4001", options);
  EXPECT_EQ(read_json(dir_ / "live.json").at("bytes"), 0);  // a sidecar exists from the start
  const auto bytes = nav_frames(10);
  writer.write(bytes);
  EXPECT_EQ(fs::file_size(file), 0u);  // buffered until the next sync
  writer.tick();                       // the interval has not passed: nothing written yet
  EXPECT_EQ(fs::file_size(file), 0u);
  // Once the interval has passed, tick() syncs.
  ASSERT_TRUE(hilt::testing::eventually([&] {
    writer.tick();
    return fs::file_size(file) == bytes.size();
  }));
  EXPECT_TRUE(read_bytes(file) == bytes);
  const auto j = read_json(dir_ / "live.json");
  EXPECT_EQ(j.at("bytes"), bytes.size());
  EXPECT_EQ(j.at("complete"), false);
  EXPECT_EQ(j.at("sha256").get<std::string>(), sha256_file_hex(file));
  EXPECT_EQ(j.at("link").at("type"), "tcp");
  EXPECT_EQ(j.at("link").at("port"), 4001);
  // The running hash continues past the snapshot.
  writer.write(bytes);
  writer.close("interrupted (SIGINT)");
  EXPECT_EQ(read_json(dir_ / "live.json").at("sha256").get<std::string>(), sha256_file_hex(file));
}

TEST_F(CaptureWriterTest, RefusesToOverwriteUnlessAsked) {
  const fs::path file = dir_ / "old.rins";
  { std::ofstream(file) << "precious"; }
  try {
    CaptureWriter writer(file, "x");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "capture file " + file.string() +
                                         " already exists (choose another name or remove it)");
  }
  EXPECT_EQ(fs::file_size(file), 8u);
  CaptureWriterOptions overwrite;
  overwrite.overwrite = true;
  CaptureWriter writer(file, "x", overwrite);
  writer.close("done");
  EXPECT_EQ(fs::file_size(file), 0u);
  EXPECT_THROW(CaptureWriter(dir_ / "a.json", "x"), InputError);
  EXPECT_THROW(CaptureWriter(dir_ / "no" / "such" / "dir.rins", "x"), Error);
}

TEST_F(CaptureWriterTest, DestructorWithoutCloseLeavesACompleteAbortedCapture) {
  const fs::path file = dir_ / "cut.rins";
  const auto bytes = nav_frames(5);
  {
    CaptureWriter writer(file, "x");
    writer.write(bytes);
  }
  EXPECT_TRUE(read_bytes(file) == bytes);
  const auto j = read_json(dir_ / "cut.json");
  EXPECT_EQ(j.at("end_reason"), "aborted");
  EXPECT_EQ(j.at("bytes"), bytes.size());
  EXPECT_EQ(j.at("link").at("type"), "other");
}

// A device that vanishes mid-capture: a clean LinkError and a file complete up to that point.
TEST_F(CaptureWriterTest, VanishedSerialDeviceLeavesAFileCompleteUpToThatPoint) {
  testing::PtyPair pty;
  SerialLink link(SerialSettings{.device = pty.slave_path(), .reconnect_s = 0});
  const fs::path file = dir_ / "vanish.rins";
  CaptureWriter writer(file, link.description());
  struct Ignore : FrameHandler {
    void on_frame(const RawFrame&) override {}
  } ignore;
  LinkPump receiver(link, ignore, &writer);
  const auto bytes = nav_frames(400);
  std::atomic<bool> drained = false;  // the reader has every byte: the unit may be unplugged
  std::thread unit([&] {
    for (std::size_t at = 0; at < bytes.size(); at += 900) {
      pty.write(std::span(bytes).subspan(at, std::min<std::size_t>(900, bytes.size() - at)));
    }
    EXPECT_TRUE(hilt::testing::eventually([&] { return drained.load(); }, 10s));
    pty.close_master();
  });
  std::string error;
  try {
    for (int i = 0; i < 200; ++i) {
      receiver.poll(50ms);
      drained = writer.bytes() == bytes.size();
    }
  } catch (const LinkError& e) {
    error = e.what();
  }
  unit.join();
  receiver.finish();
  writer.set_stats(receiver.stats());
  writer.close("link lost: " + error);
  EXPECT_EQ(error.rfind("lost " + pty.slave_path(), 0), 0u) << error;
  EXPECT_TRUE(read_bytes(file) == bytes);
  const NavCapture reread = read_nav_capture(file);
  EXPECT_EQ(reread.stats.nav, 400u);
  EXPECT_EQ(reread.stats.bytes_skipped, 0u);
  const auto j = read_json(dir_ / "vanish.json");
  EXPECT_EQ(j.at("stats").at("frames").at("nav"), 400);
  EXPECT_EQ(j.at("sha256").get<std::string>(), sha256_file_hex(file));
}

}  // namespace
}  // namespace hilt::rins_io
