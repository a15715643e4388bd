// ICD RINS-MB-1 against Modbus software hilt did not write (Debian's python3-pymodbus, run with
// the system interpreter), over real loopback TCP:
//  - a pymodbus unit server written from the ICD alone (pymodbus_unit_server.py) serves records
//    of its own; `hilt capture` takes every one of them, payload bytes equal, nothing lost, and a
//    command through hilt's link goes through the command block handshake exactly once;
//  - a pymodbus host (pymodbus_unit_poller.py) polls `hilt sim`'s unit with FC 16 + FC 3,
//    decodes the records itself and counts the overflow of a pause longer than the FIFO.
// Skipped when pymodbus is not installed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "rins_io/codec.hpp"
#include "rins_io/command_client.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/modbus_unit_link.hpp"
#include "rins_io/stream_parser.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/file_contents.hpp"
#include "tests/support/pymodbus.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt {
namespace {

using testing::ChildProcess;
using ::testing::HasSubstr;
using testing::read_bytes;
using testing::read_json;
using testing::run_program;
using namespace std::chrono_literals;

const std::string kHilt = HILT_EXE;
const std::string kHere = HILT_SOURCE_DIR "/tests/interop/";
constexpr std::size_t kNav = 84;

// The NAV payloads of a capture, in file order.
struct NavPayloads final : rins_io::FrameHandler {
  void on_frame(const rins_io::RawFrame& f) override {
    if (f.id == static_cast<std::uint8_t>(rins_io::MessageId::kNav) && f.payload.size() == kNav)
      payloads.emplace_back(f.payload.begin(), f.payload.end());
  }
  std::vector<std::vector<std::uint8_t>> payloads;
};

std::string hex(std::span<const std::uint8_t> bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : bytes) s += {digits[b >> 4], digits[b & 15]};
  return s;
}

// The payload of a command frame, as the server reports the parameters it executed.
std::string payload_hex(const rins_io::Command& c) {
  std::vector<std::uint8_t> frame;
  rins_io::encode(c, frame);
  return hex(std::span(frame).subspan(4, frame[3]));
}

class PymodbusUnit : public ::testing::Test {
 protected:
  void SetUp() override {
    python_ = testing::python_with_pymodbus();
    if (python_.empty())
      GTEST_SKIP() << "python3-pymodbus is not installed (scripts/dev setup installs it)";
  }
  std::string python_;
  testing::TempDir tmp_{"hilt-pymodbus-unit"};
};

TEST_F(PymodbusUnit, HiltCapturesEveryRecordOfAPymodbusUnitAndItsCommandsRunOnce) {
  constexpr int kRecords = 600;  // 3 s at 200 Hz; the counter wraps at 2^32 after 512 of them
  const auto report = tmp_.path() / "served.json";
  ChildProcess server({python_, kHere + "pymodbus_unit_server.py", report.string(), "--records",
                       std::to_string(kRecords), "--start", "0xFFFFFE00"});
  const std::optional<std::string> spec = server.read_line(20s);
  ASSERT_TRUE(spec) << "the pymodbus unit printed no link spec: " << server.err();
  ASSERT_THAT(*spec, HasSubstr("modbus-tcp:127.0.0.1:"));

  // Every record the unit makes, captured: it makes them for 3 s; the capture runs 5 s.
  const auto out = tmp_.path() / "c.rins";
  const auto captured =
      run_program({kHilt, "capture", "--link", *spec, "--out", out.string(), "--duration", "5"});
  ASSERT_EQ(captured.exit_code, 0) << captured.err;

  // Commands through hilt's link: the command block, then 450 reaching the sequence.
  const rins_io::SetScheme scheme{12.0f, 2, 30.0f, 180.0f};
  const rins_io::NavReset reset{40.5, 116.25, 48.0f};
  {
    const auto link = rins_io::open_link(rins_io::parse_link_spec(*spec));
    NavPayloads frames;  // whatever arrives meanwhile (none: the unit has stopped)
    rins_io::CommandClient client(*link, frames);
    client.send(scheme);
    client.send(reset);
  }
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(10s), 0) << server.err();

  const nlohmann::json served = read_json(report);
  const std::vector<std::uint8_t> served_bytes = read_bytes(report.string() + ".bin");
  ASSERT_EQ(served["served"], kRecords);
  ASSERT_EQ(served_bytes.size(), kRecords * kNav);

  NavPayloads got;
  rins_io::StreamParser parser(got);
  parser.feed(read_bytes(out));
  parser.finish();
  EXPECT_EQ(parser.stats().crc_errors, 0u);
  EXPECT_EQ(parser.stats().counter_gaps, 0u);  // contiguous, through the wrap at 2^32
  ASSERT_EQ(got.payloads.size(), static_cast<std::size_t>(kRecords));
  for (std::size_t i = 0; i < got.payloads.size(); ++i)
    ASSERT_TRUE(std::equal(got.payloads[i].begin(), got.payloads[i].end(),
                           served_bytes.begin() + static_cast<std::ptrdiff_t>(i * kNav)))
        << "record " << i << " differs from the one served";
  EXPECT_EQ(
      rins_io::decode_nav(std::span<const std::uint8_t, kNav>(got.payloads.front().data(), kNav))
          .counter,
      0xFFFFFE00u);

  const nlohmann::json side = read_json(tmp_.path() / "c.json");
  EXPECT_EQ(side["link_stats"]["records"], kRecords);
  EXPECT_EQ(side["link_stats"]["records_lost"], 0);
  EXPECT_EQ(side["link_stats"]["counter_jumps"], 0);
  EXPECT_EQ(side["link_stats"]["restarts"], 0);
  EXPECT_TRUE(side["link_events"].empty()) << side["link_events"];
  EXPECT_GT(served["requests"]["fc23"].get<int>(), kRecords / 2 - 10);  // FC 23 polls, 2 a window
  EXPECT_EQ(served["fifo_left"], 0);                                    // everything acknowledged

  // Each command executed exactly once, with the next sequence number and its payload bytes.
  const nlohmann::json& commands = served["commands"];
  ASSERT_EQ(commands.size(), 2u) << commands;
  EXPECT_EQ(commands[0]["id"], 0x10);
  EXPECT_EQ(commands[0]["params"], payload_hex(scheme));
  EXPECT_EQ(commands[1]["id"], 0x14);
  EXPECT_EQ(commands[1]["params"], payload_hex(reset));
  EXPECT_EQ(commands[1]["sequence"].get<int>(), commands[0]["sequence"].get<int>() + 1);
}

TEST_F(PymodbusUnit, APymodbusHostPollsHiltSimsUnitByTheIcdAlone) {
  // A FIFO of 1 s, so that a pause of 2.5 s overflows it by about 300 records.
  ChildProcess sim({kHilt, "sim", "--unit-modbus-port", "0", "--unit-modbus-fifo", "200",
                    "--time-scale", "1", "--lat", "40", "--lon", "116", "--height", "50"});
  ASSERT_TRUE(sim.read_line(10s)) << sim.err();  // the serial stream's pty
  const std::optional<std::string> spec = sim.read_line(10s);
  ASSERT_TRUE(spec) << sim.err();
  const std::string port =
      spec->substr(spec->rfind(':') + 1, spec->find('?') - spec->rfind(':') - 1);
  const auto polled =
      run_program({python_, kHere + "pymodbus_unit_poller.py", port, "--polls", "300", "--pause",
                   "2.5", "--scale", "1", "--lat", "40", "--lon", "116", "--height", "50"});
  sim.signal(SIGTERM);
  sim.wait(10s);
  ASSERT_FALSE(polled.out.empty()) << polled.err;
  const nlohmann::json saw = nlohmann::json::parse(polled.out);
  std::cerr << "[pymodbus host] " << polled.out;
  EXPECT_EQ(polled.exit_code, 0) << saw["failures"] << polled.err;
  EXPECT_EQ(saw["polls"], 300);
  EXPECT_GE(saw["records"].get<int>(), 200);  // over a second and a half of 200 Hz
  EXPECT_EQ(saw["breaks"], 0);                // every window just after the acknowledged one
  EXPECT_EQ(saw["depth"], 200);
  EXPECT_NEAR(saw["lat_min"].get<double>(), 40.0, 0.01);
  EXPECT_NEAR(saw["lat_max"].get<double>(), 40.0, 0.01);
  // The pause: records lost = the counter jump, counted exactly by the overflow register, and
  // as many as the rate says: 200 Hz x the pause - the FIFO's 200.
  EXPECT_EQ(saw["overflow_grown"], saw["jump"]);
  EXPECT_NEAR(saw["jump"].get<double>(), saw["expected_lost"].get<double>(),
              0.15 * saw["expected_lost"].get<double>() + 4);
  EXPECT_GT(saw["jump"].get<int>(), 200);
}

}  // namespace
}  // namespace hilt
