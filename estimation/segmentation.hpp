#pragma once
// Segmentation of a capture from its two encoder channels alone (no metadata from the procedure, so
// any capture can be analysed): inner passes at constant rate, the transitions between them
// (turn-rounds, starts from rest, stops to rest) and the outer moves (flips). Time comes from the
// unwrapped counter, so dropped frames, frames lost to CRC errors and counter wrap only leave
// larger time steps.
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "estimation/series.hpp"

namespace hilt::estimation {

inline constexpr std::size_t kNoIndex = std::numeric_limits<std::size_t>::max();

struct SegmentationOptions {
  double rest_counts_per_frame = 3.0;  // an interval moves when the encoder changes more than this
  double merge_rest_s = 0.1;           // pauses shorter than this belong to the motion around them
  double rate_tolerance = 0.005;      // relative band around the plateau rate that counts as cruise
  double rate_tolerance_dps = 0.003;  // absolute floor of that band (encoder quantisation)
  double transient_margin_s = 0.1;    // excluded beyond where the rate leaves its plateau
  double min_cruise_s = 1.0;          // shorter plateaus give no pass of constant rate
  // NAV missing for longer than this (NAV-invalid frames, a burst of lost frames) inside a ramp or
  // a flip hides how the axis moved there: that transition or flip is not used.
  double max_nav_gap_s = 0.05;
  // Returns an empty string when valid, otherwise the name of the bad field and why.
  std::string validate() const;
};

// One pass of the inner axis in one direction, from zero rate to zero rate.
struct InnerPass {
  std::size_t first = 0, last = 0;                              // sample indices
  std::size_t cruise_first = kNoIndex, cruise_last = kNoIndex;  // constant-rate part, margins off
  int direction = 0;                                            // +1 forward, -1 backward
  double rate_dps = 0;   // plateau rate magnitude (0: no plateau)
  double outer_deg = 0;  // outer encoder angle in [0, 360)
  bool has_cruise() const noexcept { return cruise_first != kNoIndex; }
};

enum class TransitionKind { kTurnRound, kStart, kStop };
const char* transition_name(TransitionKind kind) noexcept;

// Why a transition carries no stair estimate.
enum class Unusable {
  kNo,
  kNoPlateau,   // a side has no constant-rate plateau (or the capture starts or ends in motion)
  kOuterMoved,  // the outer axis moved during the inner run
  kNavGap,      // NAV missing for longer than max_nav_gap_s over the ramp
};

// A change of the inner rate between two plateaus (or rest): the ramp carries the stair.
struct InnerTransition {
  TransitionKind kind = TransitionKind::kTurnRound;
  std::size_t ramp_first = 0, ramp_last = 0;  // samples: last of the plateau before, first after
  std::size_t pivot = 0;                      // zero-rate sample (turn-round apex, start, stop)
  int dir_before = 0, dir_after = 0;          // -1, 0 (rest), +1
  double rate_before_dps = 0, rate_after_dps = 0;  // signed plateau rates (0 at rest)
  int pass_before = -1, pass_after = -1;           // indices into Segmentation::passes
  std::size_t run = 0;                             // index into Segmentation::inner_runs
  Unusable why_unusable = Unusable::kNo;
  bool usable() const noexcept { return why_unusable == Unusable::kNo; }
  double nav_gap_s = 0;  // longest stretch without a NAV point over the ramp, beyond one period
};

// Inner motion between two rests (or outer moves): its passes and transitions.
struct InnerRun {
  std::size_t first = 0, last = 0;                // rest samples bounding the motion
  std::size_t window_first = 0, window_last = 0;  // with rest padding, outer at rest throughout
  int first_pass = 0, pass_count = 0;
  double outer_deg = 0;  // at the run's middle sample (its ends may touch an outer move)
};

struct OuterMove {
  std::size_t first = 0, last = 0;  // rest samples bounding the move
  std::size_t mid = 0;              // first sample at or past the half angle
  double mid_s = 0;                 // when the half angle was crossed (interpolated over a gap)
  double angle_deg = 0;             // signed encoder change
  double start_deg = 0;             // outer angle in [0, 360) before the move
  double rate_dps = 0;              // plateau rate magnitude
  double inner_deg = 0;             // inner angle during the move
  bool inner_moved = false;         // the inner axis moved during the flip (not a clean flip)
  double nav_gap_s = 0;             // longest stretch without a NAV point during the move
  bool hidden = false;              // NAV missing for over a quarter of the move: not a usable flip
};

// Sample indices are those of the series' points (and its encoder tracks).
struct Segmentation {
  std::vector<InnerPass> passes;
  std::vector<InnerTransition> transitions;
  std::vector<InnerRun> inner_runs;
  std::vector<OuterMove> outer_moves;
};

Segmentation segment(const CaptureSeries& series, const SegmentationOptions& options = {});

}  // namespace hilt::estimation
