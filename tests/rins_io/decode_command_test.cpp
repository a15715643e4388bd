// `hilt decode` end to end: the hilt binary on the reference samples and on bad files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rins_io/capture_reader.hpp"
#include "rins_io/codec.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/reference_samples.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::rins_io {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;
using hilt::testing::reference_sample;

class DecodeCommand : public ::testing::Test {
 protected:
  hilt::testing::ChildProcess run(std::vector<std::string> args) {
    args.insert(args.begin(), {HILT_EXE, "decode"});
    return hilt::testing::ChildProcess(args);
  }
  hilt::testing::TempDir tmp_{"hilt-decode-test"};
  const fs::path dir_ = tmp_.path();
};

TEST_F(DecodeCommand, JsonStatisticsOfTheFaultsSample) {
  const auto file = reference_sample("faults-12dps.rins");
  auto p = run({file.string(), "--json"});
  ASSERT_EQ(p.wait(30s), 0) << p.err();
  const auto j = nlohmann::json::parse(p.out());
  struct Nothing : NavSampleHandler {
    void on_nav(const NavSample&) override {}
  } nothing;
  const LinkStats expected = read_capture(file, nothing);
  const auto& f = j.at("frames");
  EXPECT_EQ(f.at("nav"), expected.nav);
  EXPECT_EQ(f.at("nav"), 17225);  // faults-12dps.json: nav_sent 17251 - 26 corrupted NAV frames
  EXPECT_EQ(f.at("other"), expected.other);
  EXPECT_EQ(f.at("crc_errors"), expected.crc_errors);
  EXPECT_EQ(f.at("bytes_skipped"), expected.bytes_skipped);
  EXPECT_EQ(f.at("counter_gaps"), expected.counter_gaps);
  EXPECT_EQ(f.at("ack"), 2);
  EXPECT_EQ(j.at("bytes"), 2622450);
}

TEST_F(DecodeCommand, HumanSummary) {
  const auto file = reference_sample("grade-6-12.rins");
  auto p = run({file.string()});
  ASSERT_EQ(p.wait(30s), 0) << p.err();
  EXPECT_NE(p.out().find("NAV frames     82328 (counters 0 .. 82327, 411.640 s)"),
            std::string::npos)
      << p.out();
  EXPECT_NE(p.out().find("CRC errors     0"), std::string::npos);
}

TEST_F(DecodeCommand, CsvHasAHeaderAndOneExactRowPerNavFrame) {
  const auto file = reference_sample("grade-6-12.rins");
  auto p = run({file.string(), "--csv"});
  ASSERT_EQ(p.wait(60s), 0) << p.err();
  const NavCapture capture = read_nav_capture(file);
  std::istringstream csv(p.out());
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "time_s,heading_deg,pitch_deg,roll_deg,vel_east_mps,vel_north_mps,vel_up_mps,lat_deg,"
            "lon_deg,height_m,inner_deg,outer_deg,counter,status");
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    ASSERT_LT(rows, capture.samples.size());
    const NavSample& s = capture.samples[rows];
    std::vector<double> v;
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) v.push_back(std::stod(field));
    ASSERT_EQ(v.size(), 14u) << line;
    // Times are the counter / 200 Hz to the ms; every other double round-trips exactly.
    EXPECT_NEAR(v[0], s.time_s, 5e-4);
    EXPECT_EQ(v[1], s.heading_deg);
    EXPECT_EQ(v[4], s.vel_east_mps);
    EXPECT_EQ(v[7], s.lat_deg);
    EXPECT_EQ(v[10], s.inner_deg);
    EXPECT_EQ(v[11], s.outer_deg);
    EXPECT_EQ(v[12], static_cast<double>(s.counter));
    ++rows;
  }
  EXPECT_EQ(rows, 82328u);
}

TEST_F(DecodeCommand, FileWithoutFramesIsAnErrorWithExitCode2) {
  const auto empty = dir_ / "empty.rins";
  { std::ofstream(empty) << ""; }
  auto p = run({empty.string()});
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_EQ(p.err(),
            "hilt decode: error: " + empty.string() + ": no RINS-SER-1 frame found in 0 bytes\n");

  const auto garbage = dir_ / "garbage.rins";
  {
    std::ofstream out(garbage, std::ios::binary);
    for (int i = 0; i < 1000; ++i) out.put(static_cast<char>(i % 3 == 0 ? 0xAA : i));
  }
  auto q = run({garbage.string(), "--csv"});
  EXPECT_EQ(q.wait(10s), 2);
  EXPECT_EQ(q.out(), "");
  EXPECT_NE(q.err().find("no RINS-SER-1 frame found in 1000 bytes"), std::string::npos) << q.err();

  auto r = run({(dir_ / "missing.rins").string()});
  EXPECT_EQ(r.wait(10s), 2);
  EXPECT_EQ(r.err(), "hilt decode: error: cannot open " + (dir_ / "missing.rins").string() +
                         ": No such file or directory\n");
}

TEST_F(DecodeCommand, CsvOfAFileWithoutNavFramesIsAnError) {
  const auto acks = dir_ / "acks.rins";
  {
    std::vector<std::uint8_t> bytes;
    encode(Ack{0x10, AckResult::kOk}, bytes);
    std::ofstream out(acks, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  auto p = run({acks.string(), "--csv"});
  EXPECT_EQ(p.wait(10s), 2);
  EXPECT_EQ(p.err(),
            "hilt decode: error: " + acks.string() + ": no NAV frame found (1 other frames)\n");
  auto q = run({acks.string(), "--json"});
  EXPECT_EQ(q.wait(10s), 0);
  EXPECT_EQ(nlohmann::json::parse(q.out()).at("frames").at("ack"), 1);
}

TEST_F(DecodeCommand, JsonAndCsvExcludeEachOther) {
  auto p = run({"x.rins", "--json", "--csv"});
  EXPECT_EQ(p.wait(10s), 2);
}

}  // namespace
}  // namespace hilt::rins_io
