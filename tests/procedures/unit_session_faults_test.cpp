// The run's side of the unit's faults (drills 9 and 10): a lost line outside a capture is carried
// on, inside one it stops the run; a unit restart stops the run; both are in the capture's sidecar.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "procedures/unit_session.hpp"
#include "rins_io/codec.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::procedures {
namespace {

using ::testing::HasSubstr;

// The unit's stream is what the test hands the rig's pump.
struct StillRig final : Rig, Clock {
  turntable::Turntable& turntable() override { throw hilt::Error("no turntable"); }
  Clock& clock() override { return *this; }
  rins_io::LinkPump& unit_stream() override { return pump; }
  rins_io::UnitCommands& unit_commands() override { return commands; }
  std::string description() const override { return "test rig"; }
  double now_s() override { return 0; }
  void sleep_for(double) override {}
  rins_io::LinkPump pump;
  rins_io::SerialCommands commands{[](std::span<const std::uint8_t>) {}};
};

// The link noticed `event` (its line lost and back) after the bytes so far.
void link_event(StillRig& rig, UnitSession&, rins_io::LinkEvent event) {
  rig.pump.deliver({}, {}, {std::move(event)});
}

std::vector<std::uint8_t> nav_frames(std::uint32_t first, int n) {
  std::vector<std::uint8_t> bytes;
  for (int k = 0; k < n; ++k) {
    rins_io::NavFrame f{};
    f.counter = first + static_cast<std::uint32_t>(k);
    f.status = rins_io::kStatusNavValid;
    rins_io::encode(f, bytes);
  }
  return bytes;
}

nlohmann::json sidecar(const std::filesystem::path& capture) {
  return nlohmann::json::parse(
      std::ifstream(std::filesystem::path(capture).replace_extension(".json")));
}

class UnitSessionFaults : public ::testing::Test {
 protected:
  ::hilt::testing::TempDir tmp_{"hilt-session"};
  const std::filesystem::path dir_ = tmp_.path();
  StillRig rig_;
};

TEST_F(UnitSessionFaults, ALostLineOutsideACaptureIsCarriedOnInsideOneItStopsTheRun) {
  UnitSession session(rig_);
  rig_.pump.deliver(nav_frames(100, 10));
  EXPECT_NO_THROW(link_event(
      rig_, session, {900, rins_io::LinkEventKind::kLinkLost, "/dev/x: Input/output error"}));
  link_event(rig_, session,
             {900, rins_io::LinkEventKind::kLinkRestored, "/dev/x re-opened after 0.1 s"});
  session.open_capture(dir_ / "scheme.rins");
  rig_.pump.deliver(nav_frames(200, 10));
  try {
    link_event(rig_, session,
               {1800, rins_io::LinkEventKind::kLinkLost, "/dev/x: Input/output error"});
    FAIL() << "a capture that lost data went on";
  } catch (const hilt::Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("unit link lost at unit time 1.045 s (counter 209)"));
    EXPECT_THAT(e.what(), HasSubstr("/dev/x: Input/output error"));
    EXPECT_THAT(e.what(), HasSubstr("scheme.rins"));
  }
  const auto path = session.close_capture("aborted");
  ASSERT_TRUE(path);
  const nlohmann::json j = sidecar(path->path);
  ASSERT_EQ(j.at("link_events").size(), 1u);
  EXPECT_EQ(j["link_events"][0]["kind"], "link_lost");
  EXPECT_EQ(j["link_events"][0]["byte_offset"], 900);  // 10 frames of 90 bytes into the capture
}

TEST_F(UnitSessionFaults, AUnitRestartStopsTheRunAndTheSidecarSaysWhere) {
  UnitSession session(rig_);
  session.open_capture(dir_ / "scheme.rins");
  rig_.pump.deliver(nav_frames(30000, 124));
  try {
    rig_.pump.deliver(nav_frames(0, 10));
    FAIL() << "a restart went unnoticed";
  } catch (const hilt::Error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("the unit restarted: cycle counter began again after counter 30123 "
                          "(unit time 150.615 s), counting again from 0"));
  }
  const nlohmann::json j = sidecar(session.close_capture("aborted")->path);
  ASSERT_EQ(j.at("link_events").size(), 1u);
  EXPECT_EQ(j["link_events"][0]["kind"], "unit_restart");
  EXPECT_EQ(j["link_events"][0]["byte_offset"], 124 * 90);
}

TEST_F(UnitSessionFaults, OneCorruptedCounterIsNoRestart) {
  UnitSession session(rig_);
  std::vector<std::uint8_t> bytes = nav_frames(500, 5);
  const std::vector<std::uint8_t> odd = nav_frames(7, 1);
  bytes.insert(bytes.end(), odd.begin(), odd.end());
  const std::vector<std::uint8_t> more = nav_frames(505, 20);
  bytes.insert(bytes.end(), more.begin(), more.end());
  EXPECT_NO_THROW(rig_.pump.deliver(bytes));
}

}  // namespace
}  // namespace hilt::procedures
