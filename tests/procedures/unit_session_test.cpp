// UnitSession with a link that counts itself (the Modbus unit link's LinkReport): the capture
// phase's sidecar has the link's counters of the phase and its events at byte offsets of the
// capture file, and a unit restart the link reports starts a new counter sequence for the
// phase's frame loss.
#include "procedures/unit_session.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>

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
    rins::NavFrame nav;
    nav.counter = first + static_cast<std::uint32_t>(i);
    nav.status = 1;
    rins::encode(nav, out);
  }
  return out;
}

// Each sleep delivers the next chunk; the link's report is what the test sets.
class ChunkRig final : public Rig, private Clock {
 public:
  turntable::Turntable& turntable() override { return table_; }
  Clock& clock() override { return *this; }
  void set_unit_sink(ByteSink* sink) override { sink_ = sink; }
  void send_to_unit(std::span<const std::uint8_t>) override {}
  std::string description() const override { return "chunk rig"; }
  std::string unit_link_description() const override { return "modbus-tcp:127.0.0.1:1503?unit=1"; }
  rins::LinkReport unit_link_report() const override { return report; }
  std::size_t unit_link_events_noted() const noexcept override { return report.events.size(); }
  double now_s() override { return now_; }
  void sleep_for(double s) override {
    now_ += s;
    if (chunks.empty() || !sink_) return;
    const std::vector<std::uint8_t> chunk = std::move(chunks.front());
    chunks.pop_front();
    sink_->on_bytes(chunk);
  }

  std::deque<std::vector<std::uint8_t>> chunks;
  rins::LinkReport report;

 private:
  testing::FakeTurntable table_;
  ByteSink* sink_ = nullptr;
  double now_ = 0;
};

rins::LinkReport counted(std::uint64_t records, std::vector<rins::LinkEvent> events = {}) {
  return {{{"records", records}, {"records_lost", 0}, {"restarts", events.size()}},
          std::move(events)};
}

TEST(UnitSession, ARestartTheLinkReportsSplitsThePhaseAndTheSidecarHasThePhasesCounters) {
  ::hilt::testing::TempDir tmp("hilt-unit-session");
  ChunkRig rig;
  UnitSession unit(rig);
  rig.chunks.push_back(nav_frames(90, 10));  // before the capture
  rig.report = counted(10);
  rig.clock().sleep_for(0.05);
  unit.open_capture(tmp.path() / "c.rins");

  // 100 frames, then the unit restarts: counters from 5000, one frame of them lost. The chunk
  // that holds the restart also holds the last 20 frames before it.
  std::vector<std::uint8_t> before = nav_frames(100, 80), around = nav_frames(180, 20);
  const std::uint64_t restart_at = (10 + 100) * kNavFrameBytes;  // in the session's stream
  const std::vector<std::uint8_t> after = nav_frames(5000, 100, 50);
  around.insert(around.end(), after.begin(), after.begin() + 30 * kNavFrameBytes);
  rig.chunks.push_back(before);
  rig.chunks.push_back(around);
  rig.chunks.push_back({after.begin() + 30 * kNavFrameBytes, after.end()});
  rig.report = counted(10 + 80);
  rig.clock().sleep_for(0.05);
  rig.report = counted(10 + 100 + 30, {{restart_at, "unit_restart", "boot id 0x1 -> 0x2"}});
  rig.clock().sleep_for(0.05);
  rig.report = counted(10 + 100 + 99, rig.report.events);
  rig.clock().sleep_for(0.05);

  const PhaseStats& phase = unit.phase_stats();
  EXPECT_EQ(phase.nav, 199u);
  EXPECT_EQ(phase.streams, 2u);
  EXPECT_EQ(phase.earlier_streams_expected, 100u);
  EXPECT_NEAR(phase.frame_loss_pct(), 100.0 / 200.0, 1e-12);  // 1 of 100 + 100, not 1 of 5000
  const std::vector<rins::LinkEvent> events = unit.take_link_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].byte_offset, restart_at);
  EXPECT_TRUE(unit.take_link_events().empty());  // each event handed over once

  unit.close_capture();
  std::ifstream in(tmp.path() / "c.json");
  const nlohmann::json side = nlohmann::json::parse(in);
  EXPECT_EQ(side["link"]["type"], "modbus-tcp");
  EXPECT_EQ(side["link_stats"]["records"], 199);  // the phase's, not the link's 209
  EXPECT_EQ(side["link_stats"]["restarts"], 1);
  ASSERT_EQ(side["link_events"].size(), 1u);
  EXPECT_EQ(side["link_events"][0]["kind"], "unit_restart");
  EXPECT_EQ(side["link_events"][0]["byte_offset"], 100 * kNavFrameBytes);  // in the capture file
  EXPECT_EQ(side["bytes"], 199 * kNavFrameBytes);
}

TEST(UnitSession, WithoutEventsTheFrameLossIsOneSpan) {
  ::hilt::testing::TempDir tmp("hilt-unit-session");
  ChunkRig rig;
  UnitSession unit(rig);
  unit.open_capture(tmp.path() / "c.rins");
  rig.chunks.push_back(nav_frames(0, 200, 100));
  rig.clock().sleep_for(0.05);
  EXPECT_EQ(unit.phase_stats().streams, 1u);
  EXPECT_NEAR(unit.phase_stats().frame_loss_pct(), 0.5, 1e-12);
  unit.close_capture();
  std::ifstream in(tmp.path() / "c.json");
  const nlohmann::json side = nlohmann::json::parse(in);
  EXPECT_FALSE(side.contains("link_stats"));  // a link that counts nothing itself
}

}  // namespace
}  // namespace hilt::procedures
