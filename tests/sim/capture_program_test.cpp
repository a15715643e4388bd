// Captures at full speed, and agreement in kind with the reference samples of an independent ICD
// implementation: same stairs (sizes and signs) for the same delays at the same moments.
#include "sim/capture_program.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "rins_io/capture_reader.hpp"
#include "sim_test_util.hpp"
#include "tests/support/reference_samples.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::sim {
namespace {

using test::heading_180;
using test::mean_over;
using test::ParsingSink;
using test::vel_east;

constexpr double kStairRelTol = 0.02;       // ideal sensors
constexpr double kNoisyStairRelTol = 0.10;  // the grade sample: random walks and biases
constexpr double kLevelWindowS = 10.0;      // heading levels beside a turn-round
constexpr double kRampMarginS = 0.2;
constexpr double kFlipWindowS = 2.0;  // velocity levels beside a flip

TEST(CaptureProgram, DurationOfTheDefaultProgram) {
  const CaptureProgram p;  // 4 cycles at 1, 6 and 12 deg/s
  const double schemes = (16 * 360.02 + 12.6) + (16 * 60.12 + 12.6) + (16 * 30.24 + 12.6);
  EXPECT_NEAR(p.duration_s(), schemes + 10 + 5 + 5 + 10, 1e-9);
  EXPECT_NEAR(p.duration_s() / World::kCycleS, 1.4548e6,
              0.001e6);  // 1.45 M frames (docs/simulator.md)
}

TEST(CaptureProgram, ValidateNamesTheBadField) {
  CaptureProgram p;
  p.inner_rates_dps = {6.0, 0.05};
  try {
    p.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("inner_rates_dps[1]"), std::string::npos) << e.what();
  }
  p = CaptureProgram{};
  p.cycles = 0;
  EXPECT_THROW(p.validate(), InputError);
  p = CaptureProgram{};
  p.compensation_s = std::array<double, 2>{0.0, 0.02};
  EXPECT_THROW(p.validate(), InputError);
}

TEST(CaptureProgram, WritesEveryFrameToTheFileAsTheUnitSendsThem) {
  const hilt::testing::TempDir dir("hilt-sim-capture");
  const std::filesystem::path path = dir.file("capture.rins");
  CaptureProgram p;
  p.inner_rates_dps = {60.0, 30.0};
  p.cycles = 1;
  p.compensation_s = std::array<double, 2>{1e-4, 2e-4};
  WorldConfig c;
  c.seed = 5;
  {
    World w(c);
    FileSink file(path);
    const CaptureSummary s = run_capture(w, p, file);
    file.close();
    ASSERT_EQ(s.schemes.size(), 2u);
    EXPECT_NEAR(s.duration_s, p.duration_s(), 0.01);
    EXPECT_EQ(s.schemes[0].t_start_s, 10.0);
    EXPECT_EQ(w.compensation_s()[1], 2e-4);
  }
  const rins_io::NavCapture capture = rins_io::read_nav_capture(path);
  EXPECT_NEAR(static_cast<double>(capture.samples.size()), p.duration_s() / World::kCycleS, 2.0);
  EXPECT_EQ(capture.stats.other, 5u);  // ACKs: SET_COMPENSATION, 2 x (SET_SCHEME, START_SCHEME)
  EXPECT_EQ(capture.stats.crc_errors, 0u);
  EXPECT_EQ(capture.stats.counter_gaps, 0u);
  // The same program on the same seed in memory gives the same bytes.
  World w(c);
  rins_io::VectorSink memory;
  run_capture(w, p, memory);
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> file_bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(file_bytes, memory.bytes());
  EXPECT_THROW(FileSink("/nonexistent-dir/x.rins"), Error);
}

// ---- agreement with the reference samples ---------------------------------------------------

std::optional<nlohmann::json> load_truth(const std::string& name) {
  return hilt::testing::reference_truth(std::filesystem::path(name).stem().string());
}

std::vector<rins_io::NavFrame> parse_file(const std::string& name) {
  std::ifstream in(hilt::testing::reference_sample(name), std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  ParsingSink sink;
  sink.on_bytes(bytes);
  return std::move(sink.frames.nav);
}

double heading_step(const std::vector<rins_io::NavFrame>& f, const nlohmann::json& reversal) {
  const double before = reversal["t_cruise_end_before"], after = reversal["t_cruise_start_after"];
  return mean_over(f, after + kRampMarginS, after + kLevelWindowS, heading_180) -
         mean_over(f, before - kLevelWindowS, before - kRampMarginS, heading_180);
}

double velocity_step(const std::vector<rins_io::NavFrame>& f, const nlohmann::json& move) {
  const double t0 = move["t_start"], t1 = move["t_end"];
  return mean_over(f, t1, t1 + kFlipWindowS, vel_east) -
         mean_over(f, t0 - kFlipWindowS, t0, vel_east);
}

std::vector<rins_io::NavFrame> own_capture(const nlohmann::json& truth, std::vector<double> rates) {
  WorldConfig c;
  c.make_ideal();
  c.encoder_delay_s = truth["dt_ge_s"];
  c.accel_delay_s = truth["dt_ga_s"];
  CaptureProgram p;
  p.inner_rates_dps = std::move(rates);
  p.cycles = truth["options"]["cycles"];
  p.rest_before_s = truth["options"]["settle_before"];
  p.gap_s = truth["options"]["gap"];
  World w(c);
  ParsingSink sink;
  run_capture(w, p, sink);
  return std::move(sink.frames.nav);
}

TEST(SharedSamples, GradeSampleStairsAgreeInSizeAndSign) {
  const auto truth = load_truth("grade-6-12.json");
  const std::vector<rins_io::NavFrame> ours = own_capture(*truth, {6.0, 12.0});
  const std::vector<rins_io::NavFrame> theirs = parse_file("grade-6-12.rins");
  EXPECT_EQ(ours.size(), truth->at("n_cycles").get<std::size_t>());
  for (const auto& r : truth->at("inner_reversals")) {
    const double expected = r["expected_dheading_deg"];
    const double mine = heading_step(ours, r), sample = heading_step(theirs, r);
    EXPECT_NEAR(mine, expected, kStairRelTol * std::abs(expected)) << "reversal at " << r["t"];
    EXPECT_NEAR(sample, expected, kNoisyStairRelTol * std::abs(expected)) << r["t"];
    std::printf("[ figure ] reversal t=%.2f phi_out=%3.0f: ours %+.5e, sample %+.5e, truth %+.5e\n",
                r["t"].get<double>(), r["phi_out_deg"].get<double>(), mine, sample, expected);
  }
  for (const auto& m : truth->at("outer_moves")) {
    const double expected = m["expected_dve_mps"];
    const double mine = velocity_step(ours, m), sample = velocity_step(theirs, m);
    EXPECT_NEAR(mine, expected, kStairRelTol * std::abs(expected)) << "flip at " << m["t_start"];
    EXPECT_NEAR(sample, expected, kNoisyStairRelTol * std::abs(expected)) << m["t_start"];
    std::printf("[ figure ] flip t=%.2f %+4.0f deg: ours %+.6f, sample %+.6f, truth %+.6f m/s\n",
                m["t_start"].get<double>(), m["angle_deg"].get<double>(), mine, sample, expected);
  }
}

TEST(SharedSamples, IdealPaperSampleFirstBlockAgrees) {
  const auto truth = load_truth("ideal-paper-1-6-12-steps1-2.json");
  // Its block at 1 deg/s runs steps 1-2 from the start status, as our first scheme does.
  const std::vector<rins_io::NavFrame> ours = own_capture(*truth, {1.0});
  const std::vector<rins_io::NavFrame> theirs = parse_file("ideal-paper-1-6-12-steps1-2.rins");
  const auto& r = truth->at("inner_reversals").at(0);
  const auto& m = truth->at("outer_moves").at(0);
  ASSERT_EQ(r["rate_before_dps"].get<double>(), 1.0);
  const double dh = r["expected_dheading_deg"], dv = m["expected_dve_mps"];
  EXPECT_NEAR(heading_step(ours, r), dh, kStairRelTol * std::abs(dh));
  EXPECT_NEAR(heading_step(theirs, r), dh, kStairRelTol * std::abs(dh));
  EXPECT_NEAR(velocity_step(ours, m), dv, kStairRelTol * std::abs(dv));
  EXPECT_NEAR(velocity_step(theirs, m), dv, kStairRelTol * std::abs(dv));
  std::printf(
      "[ figure ] paper 1 deg/s: heading step ours %+.5e sample %+.5e truth %+.5e; "
      "flip ours %+.6f sample %+.6f truth %+.6f\n",
      heading_step(ours, r), heading_step(theirs, r), dh, velocity_step(ours, m),
      velocity_step(theirs, m), dv);
}

}  // namespace
}  // namespace hilt::sim
