#include "harness/report/report_sections.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "harness/report/report_plots.hpp"
#include "harness/report/report_text.hpp"

namespace hilt::report {
namespace {

constexpr double kMdegPerDeg = 1e3;
constexpr double kUsPerS = 1e6;

std::string micro(double seconds) { return fixed(seconds * kUsPerS, 2); }

template <typename Pred>
bool any_capture(const std::vector<ReportCapture>& captures, Pred pred) {
  return std::any_of(captures.begin(), captures.end(), pred);
}

bool has_gyro_encoder(const ReportCapture& c) { return c.result().gyro_encoder.has_value(); }
bool has_gyro_accel(const ReportCapture& c) { return c.result().gyro_accel.has_value(); }

// " Captures: a.rins, b.rins." (empty without captures).
std::string capture_list(const std::vector<ReportCapture>& captures) {
  std::string list;
  for (const ReportCapture& c : captures) list += (list.empty() ? " Captures: " : ", ") + c.name;
  return list.empty() ? list : list + ".";
}

std::string stream_note(const ReportCapture& c) {
  const estimation::FrameStats& st = c.series().frames;
  const auto& pts = c.series().points;
  const double duration_s = pts.size() > 1 ? pts.back().time_s - pts.front().time_s : 0.0;
  return c.name + ": " + std::to_string(st.nav) + " NAV frames over " + fixed(duration_s, 1) +
         " s, " + std::to_string(st.crc_errors) + " CRC errors, " +
         std::to_string(st.counter_gaps) + " counter gaps, " + std::to_string(st.bytes_skipped) +
         " bytes skipped; " + std::to_string(plotted_turn_rounds(c)) + " turn-rounds, " +
         std::to_string(plotted_flips(c)) + " flips plotted";
}

// Why the estimator has no result for a capture, and what is drawn instead.
std::string no_result_note(const ReportCapture& c, const std::string& estimator,
                           const std::string& reason, const std::string& events) {
  return c.name + ": estimation library: no " + estimator + " result (" + reason +
         "); raw data plotted around its segmentation's " + events;
}

// The estimator's figures for a capture, then its own notes (events it skipped and why).
std::vector<std::string> result_notes(const ReportCapture& c, const std::string& figures,
                                      const std::vector<std::string>& notes) {
  std::vector<std::string> out{c.name + ": estimation library: " + figures};
  for (const std::string& note : notes) out.push_back(c.name + ": " + note);
  return out;
}

std::vector<std::string> gyro_encoder_notes(const ReportCapture& c) {
  const estimation::AnalysisResult& r = c.result();
  if (!r.gyro_encoder)
    return {no_result_note(c, "gyro-encoder", r.gyro_encoder_reason, "turn-rounds")};
  const estimation::GyroEncoderResult& g = *r.gyro_encoder;
  return result_notes(
      c,
      "dt_ge " + micro(g.delay_s) + " ± " + micro(g.stderr_s) + " µs, h " +
          fixed(g.hysteresis_deg * kMdegPerDeg, 4) + " ± " +
          fixed(g.hysteresis_stderr_deg * kMdegPerDeg, 4) + " mdeg" +
          (g.hysteresis_significant ? " (significant)" : "") + ", linear: " +
          (g.linearity_checked ? (g.linear ? "yes" : "NO") : "not checked (one rate)"),
      g.notes);
}

std::vector<std::string> gyro_accel_notes(const ReportCapture& c) {
  const estimation::AnalysisResult& r = c.result();
  if (!r.gyro_accel) {
    return {no_result_note(c, "gyro-accelerometer", r.gyro_accel_reason, "outer moves")};
  }
  const estimation::GyroAccelResult& g = *r.gyro_accel;
  return result_notes(c,
                      "dt_ga " + micro(g.delay_s) + " ± " + micro(g.stderr_s) + " µs over " +
                          std::to_string(g.flips.size()) + " flips, consistent: " +
                          (g.consistency_checked ? (g.consistent ? "yes" : "NO") : "not checked"),
                      g.notes);
}

// The mean of the up-flip and down-flip means of the estimator's flips, when there are both.
std::optional<std::string> flip_mean_note(const std::vector<ReportCapture>& captures) {
  double up_sum = 0, down_sum = 0;
  int up = 0, down = 0;
  for (const ReportCapture& c : captures) {
    if (!c.result().gyro_accel) continue;
    for (const estimation::FlipEvent& f : c.result().gyro_accel->flips) {
      if (f.gain_mps_per_s == 0) continue;
      (f.angle_deg > 0 ? up_sum : down_sum) += f.stair_mps / f.gain_mps_per_s;
      (f.angle_deg > 0 ? up : down)++;
    }
  }
  if (up == 0 || down == 0) return std::nullopt;
  return "Mean of the up-flip and down-flip means (bias term cancels): dt_ga " +
         fixed(0.5 * (up_sum / up + down_sum / down) * kUsPerS, 1) + " µs (estimator's flips, " +
         std::to_string(up + down) + " flips).";
}

ReportSection new_section(const std::string& title, const std::string& context, std::string text) {
  ReportSection s;
  s.title = title + (context.empty() ? "" : " — " + context);
  s.text = std::move(text);
  return s;
}

template <typename T>
void append(std::vector<T>& to, std::vector<T> from) {
  for (T& x : from) to.push_back(std::move(x));
}

ReportSection heading_section(const std::vector<ReportCapture>& captures,
                              const std::optional<estimation::GyroEncoderResult>& combined,
                              const std::string& context) {
  ReportSection s = new_section(
      "Heading around the turn-rounds", context,
      "Heading of the body frame around each reversal of the inner axis, relative to the level "
      "before it and normalised by the reversal's direction and cos φ_out, so that a positive "
      "step is 2·ω·dt_ge + h for every turn-round.");
  if (combined) {
    s.text +=
        " Dashed: the estimation library's fitted heading before and after (its joint model, "
        "drawn as lines), extrapolated to the turn-round; the shaded transient is left out.";
    s.plots = turn_round_plots(captures, *combined);
  }
  if (any_capture(captures, [](const auto& c) { return !has_gyro_encoder(c); })) {
    s.text +=
        " Plots marked “no estimate” show the raw heading around the estimation library's own "
        "turn-rounds, relative to the heading where each ramp starts (at the apex when the passes "
        "have no constant-rate plateau), without fits.";
    for (const ReportCapture& c : captures) append(s.plots, raw_turn_round_plots(c));
  }
  s.text += capture_list(captures);
  for (const ReportCapture& c : captures) s.notes.push_back(stream_note(c));
  for (const ReportCapture& c : captures) append(s.notes, gyro_encoder_notes(c));
  if (s.plots.empty()) s.notes.push_back("No turn-rounds of the inner axis found.");
  return s;
}

ReportSection stair_section(const std::vector<ReportCapture>& captures,
                            const std::optional<estimation::GyroEncoderResult>& combined,
                            const std::string& context) {
  ReportSection s = new_section(
      "Stair against rate", context,
      "Mean normalised stair at each inner rate with its standard error, and the line "
      "stair = 2·dt_ge·ω + h: slope 2·dt_ge, intercept h (encoder hysteresis). A stair that does "
      "not scale with the rate shows up as points off the line.");
  const auto estimated = std::count_if(captures.begin(), captures.end(), has_gyro_encoder);
  const std::string source = estimated > 1 ? "estimation library, cross-rate fit over " +
                                                 std::to_string(estimated) + " captures"
                                           : "estimation library";
  s.plots.push_back(stair_rate_plot(combined ? &*combined : nullptr, source));
  if (!combined) return s;
  for (const estimation::RateStair& r : turn_round_stairs(*combined)) {
    s.notes.push_back(fixed(r.rate_dps, 2) + " °/s: stair " + fixed(r.stair_deg * kMdegPerDeg, 4) +
                      " ± " + fixed(r.stderr_deg * kMdegPerDeg, 4) + " mdeg over " +
                      std::to_string(r.turnrounds) + " turn-round(s)");
  }
  return s;
}

ReportSection flip_section(const std::vector<ReportCapture>& captures, const std::string& context) {
  ReportSection s = new_section(
      "Velocity around the outer flips", context,
      "Horizontal velocity across the outer axis (east at East-North-Up) around each flip, "
      "relative to the level before it.");
  if (any_capture(captures, has_gyro_accel)) {
    s.text +=
        " Dashed: the estimation library's fitted velocity before and after, extrapolated to "
        "mid-flip; the step is g·Δθ·dt_ga plus an accelerometer-bias term that does not change "
        "sign with the flip direction, so flips of both directions are averaged.";
  }
  if (any_capture(captures, [](const auto& c) { return !has_gyro_accel(c); })) {
    s.text +=
        " Plots marked “no estimate” show the raw velocity around the estimation library's own "
        "outer moves, relative to the velocity before each move, without fits.";
  }
  for (const ReportCapture& c : captures) append(s.plots, flip_plots(c));
  if (s.plots.empty()) s.notes.push_back("No outer flips found.");
  if (auto mean = flip_mean_note(captures)) s.notes.push_back(*mean);
  for (const ReportCapture& c : captures) append(s.notes, gyro_accel_notes(c));
  return s;
}

}  // namespace

std::vector<ReportSection> capture_sections(const std::vector<ReportCapture>& captures,
                                            const std::string& context) {
  const std::optional<estimation::GyroEncoderResult> combined = combined_gyro_encoder(captures);
  return {heading_section(captures, combined, context), stair_section(captures, combined, context),
          flip_section(captures, context)};
}

}  // namespace hilt::report
