// UnitSession with a link that counts itself (the Modbus unit link's LinkReport): the capture
// phase's sidecar has the link's counters of the phase and its events at byte offsets of the
// capture file, and a unit restart the link reports starts a new counter sequence for the
// phase's frame loss.
#include "procedures/unit_session.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "fake_rig.hpp"  // FakeTurntable
#include "rins_io/codec.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::procedures {
namespace {

constexpr std::uint64_t kNavFrameBytes = 6 + 84;

std::vector<std::uint8_t> nav_frames(std::uint32_t first, int count, int skip = -1) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) {
    if (i == skip) continue;
    rins_io::NavFrame nav;
    nav.counter = first + static_cast<std::uint32_t>(i);
    nav.status = 1;
    rins_io::encode(nav, out);
  }
  return out;
}

// A link whose reads return the chunks the test queued, with the counters and events it sets.
class ScriptedLink final : public rins_io::Link {
 public:
  rins_io::ReadResult read_some(std::span<std::uint8_t> buffer,
                                std::chrono::milliseconds) override {
    if (chunks.empty()) return {};
    std::vector<std::uint8_t>& chunk = chunks.front();
    const std::size_t n = std::min(chunk.size(), buffer.size());  // the rest at the next read
    std::copy_n(chunk.begin(), n, buffer.begin());
    chunk.erase(chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(n));
    if (chunk.empty()) chunks.pop_front();
    return {n, std::chrono::steady_clock::now()};
  }
  void write(std::span<const std::uint8_t>) override {}
  void close() noexcept override {}
  std::string description() const override { return "modbus-tcp:127.0.0.1:1503?unit=1"; }
  rins_io::LinkCounters counters() const override { return report.counters; }
  std::vector<rins_io::LinkEvent> take_events() override {
    std::vector<rins_io::LinkEvent> fresh(report.events.begin() + static_cast<long>(taken_),
                                          report.events.end());
    taken_ = report.events.size();
    return fresh;
  }

  std::deque<std::vector<std::uint8_t>> chunks;
  rins_io::LinkReport report;

 private:
  std::size_t taken_ = 0;
};

// Each sleep pumps one read of the scripted link (the next chunk).
class ChunkRig final : public Rig, private Clock {
 public:
  turntable::Turntable& turntable() override { return table_; }
  Clock& clock() override { return *this; }
  rins_io::LinkPump& unit_stream() override { return pump_; }
  rins_io::UnitCommands& unit_commands() override { return commands_; }
  std::string description() const override { return "chunk rig"; }
  std::string unit_link_description() const override { return link.description(); }
  double now_s() override { return now_; }
  void sleep_for(double s) override {
    now_ += s;
    pump_.poll(std::chrono::milliseconds(0));
  }

  ScriptedLink link;

 private:
  testing::FakeTurntable table_;
  rins_io::LinkPump pump_{&link};
  rins_io::SerialCommands commands_{[](std::span<const std::uint8_t>) {}};
  double now_ = 0;
};

rins_io::LinkReport counted(std::uint64_t records, std::vector<rins_io::LinkEvent> events = {}) {
  return {{{"records", records}, {"records_lost", 0}, {"counter_jumps", events.size()}},
          std::move(events)};
}

TEST(UnitSession, ACounterJumpTheLinkReportsSplitsThePhaseAndTheSidecarHasThePhasesCounters) {
  ::hilt::testing::TempDir tmp("hilt-unit-session");
  ChunkRig rig;
  UnitSession unit(rig);
  rig.link.chunks.push_back(nav_frames(90, 10));  // before the capture
  rig.link.report = counted(10);
  rig.clock().sleep_for(0.05);
  unit.open_capture(tmp.path() / "c.rins");

  // 100 frames, then the counters jump (a new stream): from 5000, one frame of them lost. The
  // chunk that holds the jump also holds the last 20 frames before it.
  std::vector<std::uint8_t> before = nav_frames(100, 80), around = nav_frames(180, 20);
  const std::uint64_t restart_at = (10 + 100) * kNavFrameBytes;  // in the session's stream
  const std::vector<std::uint8_t> after = nav_frames(5000, 100, 50);
  around.insert(around.end(), after.begin(), after.begin() + 30 * kNavFrameBytes);
  rig.link.chunks.push_back(before);
  rig.link.chunks.push_back(around);
  rig.link.chunks.push_back({after.begin() + 30 * kNavFrameBytes, after.end()});
  rig.link.report = counted(10 + 80);
  rig.clock().sleep_for(0.05);
  rig.link.report = counted(
      10 + 100 + 30, {{restart_at, rins_io::LinkEventKind::kCounterJump, "counter 199 then 5000"}});
  rig.clock().sleep_for(0.05);
  rig.link.report = counted(10 + 100 + 99, rig.link.report.events);
  rig.clock().sleep_for(0.05);

  const PhaseStats& phase = unit.phase_stats();
  EXPECT_EQ(phase.nav, 199u);
  EXPECT_EQ(phase.streams, 2u);
  EXPECT_EQ(phase.earlier_streams_expected, 100u);
  EXPECT_NEAR(phase.frame_loss_pct(), 100.0 / 200.0, 1e-12);  // 1 of 100 + 100, not 1 of 5000
  const std::vector<rins_io::LinkEvent> events = unit.take_link_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].byte_offset, restart_at);
  EXPECT_TRUE(unit.take_link_events().empty());  // each event handed over once

  unit.close_capture();
  std::ifstream in(tmp.path() / "c.json");
  const nlohmann::json side = nlohmann::json::parse(in);
  EXPECT_EQ(side["link"]["type"], "modbus-tcp");
  EXPECT_EQ(side["link_stats"]["records"], 199);  // the phase's, not the link's 209
  EXPECT_EQ(side["link_stats"]["counter_jumps"], 1);
  ASSERT_EQ(side["link_events"].size(), 1u);
  EXPECT_EQ(side["link_events"][0]["kind"], "counter_jump");
  EXPECT_EQ(side["link_events"][0]["byte_offset"], 100 * kNavFrameBytes);  // in the capture file
  EXPECT_EQ(side["bytes"], 199 * kNavFrameBytes);
}

// The link's word for a restart (the Modbus unit's boot id) decides it: the run stops at its byte,
// the capture ends there with the event in its sidecar, and the counters of the new stream (which
// began again) are not a second restart.
TEST(UnitSession, ARestartTheLinkReportsStopsTheRunOnceAtItsByte) {
  ::hilt::testing::TempDir tmp("hilt-unit-session");
  ChunkRig rig;
  UnitSession unit(rig);
  unit.open_capture(tmp.path() / "c.rins");
  const std::uint64_t restart_at = 50 * kNavFrameBytes;
  std::vector<std::uint8_t> chunk = nav_frames(1000, 50);
  const std::vector<std::uint8_t> after = nav_frames(0, 10);
  chunk.insert(chunk.end(), after.begin(), after.end());
  rig.link.chunks.push_back(chunk);
  rig.link.report = {{{"restarts", 1}},
                     {{restart_at, rins_io::LinkEventKind::kUnitRestart, "boot id 0x1 -> 0x2"}}};
  try {
    rig.clock().sleep_for(0.05);
    FAIL() << "a restart went on";
  } catch (const hilt::Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("the unit restarted: boot id 0x1 -> 0x2"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("c.rins is kept up to there"));
  }
  EXPECT_EQ(unit.phase_stats().nav, 50u);
  rig.link.chunks.push_back(nav_frames(10, 20));
  EXPECT_NO_THROW(rig.clock().sleep_for(0.05));  // the new stream's counters: no second restart
  unit.close_capture("aborted");
  std::ifstream in(tmp.path() / "c.json");
  const nlohmann::json side = nlohmann::json::parse(in);
  ASSERT_EQ(side["link_events"].size(), 1u);
  EXPECT_EQ(side["link_events"][0]["kind"], "unit_restart");
  EXPECT_EQ(side["link_events"][0]["byte_offset"], restart_at);
}

TEST(UnitSession, WithoutEventsTheFrameLossIsOneSpan) {
  ::hilt::testing::TempDir tmp("hilt-unit-session");
  ChunkRig rig;
  UnitSession unit(rig);
  unit.open_capture(tmp.path() / "c.rins");
  rig.link.chunks.push_back(nav_frames(0, 200, 100));
  rig.clock().sleep_for(0.05);
  rig.clock().sleep_for(0.05);  // more than one read holds
  EXPECT_EQ(unit.phase_stats().streams, 1u);
  EXPECT_NEAR(unit.phase_stats().frame_loss_pct(), 0.5, 1e-12);
  unit.close_capture();
  std::ifstream in(tmp.path() / "c.json");
  const nlohmann::json side = nlohmann::json::parse(in);
  EXPECT_FALSE(side.contains("link_stats"));  // a link that counts nothing itself
}

}  // namespace
}  // namespace hilt::procedures
