#pragma once
// Test fixture: `hilt sim --tt-protocol acl` as separate hardware (the table an ACUTROL3000
// controller in ACL over loopback TCP or on a pty, in either reply framing; the unit on a loopback
// TCP port), the station file that reaches it (the keeper recording to a file of the test's), the
// database of the runs, and a second connection to the controller to see what it reports.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "harness/station/station.hpp"
#include "tests/integration/hilt_sim_fixture.hpp"
#include "turntable/acl_link.hpp"
#include "turntable/acl_reply.hpp"

namespace hilt {

enum class AclLine { kTcpPrefixed, kTcpLine, kPtyPrefixed, kPtyLine };

// As kMidScheme, for an ACL table: enabling it takes no foreign-master watch, so ci-drill's first
// scheme begins about 0.55 s of wall time after hilt sim starts at kTimeScale (165 rig s) and ends
// 430 rig s later; 380 is 215 rig s into it, and still 125 with 0.3 s of wall time lost to load.
constexpr double kAclMidScheme = 380;

inline bool over_pty(AclLine l) { return l == AclLine::kPtyPrefixed || l == AclLine::kPtyLine; }
inline bool line_framed(AclLine l) { return l == AclLine::kTcpLine || l == AclLine::kPtyLine; }

class HiltAclSimTest : public ::testing::Test {
 protected:
  void start(AclLine line, const std::vector<std::string>& extra = {},
             double time_scale = kTimeScale) {
    line_ = line;
    port_ = free_port();
    std::vector<std::string> args{kHilt,
                                  "sim",
                                  "--rins-tcp=0",
                                  "--tt-protocol",
                                  "acl",
                                  "--acl-framing",
                                  line_framed(line) ? "line" : "prefixed"};
    for (const std::string& a : sim_world_args(time_scale)) args.push_back(a);
    const std::filesystem::path tty = dir_ / "acl-tty";
    if (over_pty(line)) {
      args.insert(args.end(), {"--acl-pty", "--acl-pty-link", tty.string()});
    } else {
      args.push_back("--acl-port=" + std::to_string(port_));
    }
    args.insert(args.end(), extra.begin(), extra.end());
    sim_ = std::make_unique<ChildProcess>(args);
    const std::optional<std::string> unit = sim_->read_line(10s);
    ASSERT_TRUE(unit && unit->starts_with("tcp:127.0.0.1:")) << sim_->err();
    const std::optional<std::string> table = sim_->read_line(10s);
    ASSERT_TRUE(table && table->starts_with("acl")) << sim_->err();
    std::string turntable =
        over_pty(line)
            ? "  type: acl_serial\n  device: " + tty.string() + "\n  baud: 9600\n"
            : "  type: acl_tcp\n  host: 127.0.0.1\n  port: " + std::to_string(port_) + "\n";
    turntable += std::string("  framing: ") + (line_framed(line) ? "line" : "prefixed") +
                 "\n  timeout_ms: " + std::to_string(timeout_ms_) +
                 "\n  keeper_record: " + (dir_ / "keeper.log").string() + "\n";
    station_ = dir_ / "station.yaml";
    std::ofstream(station_) << "station: hilt-acl-test\nturntable:\n"
                            << turntable << "unit:\n  link: " << *unit << "\n"
                            << kSimSiteAndLimits;
    db_ = dir_ / "hilt.db";
  }
  void TearDown() override {
    if (sim_) {
      sim_->signal(SIGTERM);
      sim_->wait(5s);
    }
  }

  // What the controller answers a query on a connection of its own (TCP), or on the pty between
  // hilt's commands (the serial line has one host: only when hilt is not using it).
  std::string ask(const std::string& message) {
    turntable::AclOptions o = station::acl_options(station::load_station(station_));
    o.response_timeout_s = 0.5;
    std::string reply;
    EXPECT_TRUE(eventually(
        [&] {
          try {
            turntable::AclLink link(o);
            reply = link.request(message);
            return true;
          } catch (const Error&) {
            return false;
          }
        },
        15s, 100ms))
        << "the controller never answered " << message;
    return reply;
  }

  // Every axis Off, unservoed (interlock open, or a fault's until reset) and at rest, the lockout
  // off: the safe stop's end state.
  void expect_table_safe() {
    const std::vector<std::string> r = turntable::split_results(
        ask(":Mode? 1;:Mode? 2;:Mode? 3;:Interlock? 1;:Interlock? 2;:Interlock? 3;:Utility:"
            "Lockout?;:Read:Rate? 1;Rate? 2;Rate? 3"));
    ASSERT_EQ(r.size(), 10u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(r[i], "O") << "axis " << i + 1;
      EXPECT_NE(r[3 + i], "Close") << "axis " << i + 1;  // Open, or Fault until reset
      EXPECT_NEAR(turntable::parse_acl_number(r[7 + i], "rate"), 0, 1e-6) << "axis " << i + 1;
    }
    EXPECT_EQ(r[6], "OFF");
  }

  std::vector<std::string> run_args() const {
    return {kHilt,  "run",        "ci-acceptance", "--station", station_.string(),
            "--db", db_.string(), "--unit",        "SN-ACL-1",  "--operator",
            "ci",   "--yes"};
  }

  testing::TempDir tmp_{"hilt-acl-sim"};
  const std::filesystem::path dir_ = tmp_.path();
  std::filesystem::path station_, db_;
  int port_ = 0;
  int timeout_ms_ = 500;  // the station's response timeout
  AclLine line_ = AclLine::kTcpPrefixed;
  std::unique_ptr<ChildProcess> sim_;
};

}  // namespace hilt
