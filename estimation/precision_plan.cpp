#include "estimation/precision_plan.hpp"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <cmath>

#include "core/error.hpp"
#include "estimation/gyro_accel.hpp"
#include "estimation/rate_linearity.hpp"

namespace hilt::estimation {
namespace {

constexpr double kMicroG = 9.80665e-6;   // m/s^2
constexpr double kPatternDelayS = 1e-6;  // scale of the non-linearity pattern (any: chi^2 ~ d^2)

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The analysis options with the noise given instead of estimated.
AnalysisOptions with_noise(AnalysisOptions options, const UnitNoise& noise) {
  if (const std::string bad = noise.validate(); !bad.empty())
    throw InputError("unit noise: " + bad);
  options.gyro_encoder.assumed_arw_dpsh = noise.gyro_arw_dpsh;
  options.gyro_accel.assumed_vrw_mps_per_rts = noise.accel_vrw_ug_rhz * kMicroG;
  return options;
}

// What the plan reads of an analysis (or of the fits over replicated events).
void read_gyro_encoder(const std::optional<GyroEncoderResult>& ge, const std::string& reason,
                       const GyroEncoderOptions& options, PrecisionPrediction& p) {
  if (!ge) {
    p.gyro_encoder_reason = reason;
    return;
  }
  p.dt_ge_stderr_s = ge->stderr_s;
  if (ge->hysteresis_estimated) p.hysteresis_stderr_deg = ge->hysteresis_stderr_deg;
  p.min_nonlinearity_s = min_detectable_nonlinearity_s(*ge, options);
  p.inner_events = static_cast<int>(ge->events.size());
}

void read_gyro_accel(const std::optional<GyroAccelResult>& ga, const std::string& reason,
                     PrecisionPrediction& p) {
  if (!ga) {
    p.gyro_accel_reason = reason;
    return;
  }
  p.dt_ga_stderr_s = ga->stderr_s;
  p.flips = static_cast<int>(ga->flips.size());
}

// The events and flips of one block of an analysis (by their times).
struct BlockEvents {
  std::vector<InnerEvent> events;
  std::vector<FlipEvent> flips;
};

std::vector<BlockEvents> split_by_block(const AnalysisResult& a,
                                        const std::vector<double>& block_start_s) {
  std::vector<BlockEvents> blocks(block_start_s.size());
  auto block_of = [&](double t) {
    std::size_t b = 0;
    while (b + 1 < block_start_s.size() && t >= block_start_s[b + 1]) ++b;
    return b;
  };
  if (a.gyro_encoder)
    for (const InnerEvent& e : a.gyro_encoder->events)
      blocks[block_of(e.time_s)].events.push_back(e);
  if (a.gyro_accel)
    for (const FlipEvent& f : a.gyro_accel->flips) blocks[block_of(f.mid_s)].flips.push_back(f);
  return blocks;
}

// k blocks: the first, k - 2 middle ones and the last, through the estimators' final fits.
PrecisionPrediction combine(const std::vector<BlockEvents>& parts, int k, double gravity_mps2,
                            const AnalysisOptions& options) {
  std::vector<const BlockEvents*> used{&parts.front()};
  for (int i = 0; i < k - 2; ++i) used.push_back(&parts[1]);
  used.push_back(&parts.back());
  GyroEncoderResult ge;
  GyroAccelResult ga;
  ga.gravity_mps2 = gravity_mps2;
  for (const BlockEvents* b : used) {
    ge.events.insert(ge.events.end(), b->events.begin(), b->events.end());
    ga.flips.insert(ga.flips.end(), b->flips.begin(), b->flips.end());
  }
  PrecisionPrediction p;
  p.blocks = k;
  std::optional<GyroEncoderResult> ge_fit;
  if (!ge.events.empty()) {
    fit_across_rates(ge, options.gyro_encoder);
    ge_fit = std::move(ge);
  }
  std::optional<GyroAccelResult> ga_fit;
  if (!ga.flips.empty()) {
    fit_flips(ga, options.gyro_accel);
    ga_fit = std::move(ga);
  }
  read_gyro_encoder(ge_fit, "no usable inner event", options.gyro_encoder, p);
  read_gyro_accel(ga_fit, "no usable flip", p);
  return p;
}

}  // namespace

std::string UnitNoise::validate() const {
  if (!(gyro_arw_dpsh > 0 && std::isfinite(gyro_arw_dpsh))) return "gyro_arw_dpsh must be > 0";
  if (!(accel_vrw_ug_rhz > 0 && std::isfinite(accel_vrw_ug_rhz)))
    return "accel_vrw_ug_rhz must be > 0";
  return {};
}

UnitNoise noise_from_analysis(const AnalysisResult& result, const UnitNoise& fallback,
                              std::vector<std::string>& notes) {
  UnitNoise noise = fallback;
  std::vector<double> arw, vrw;
  if (result.gyro_encoder)
    for (const HeadingRunFit& run : result.gyro_encoder->runs)
      if (run.arw_dpsh > 0) arw.push_back(run.arw_dpsh);
  if (result.gyro_accel)
    for (const FlipEvent& f : result.gyro_accel->flips)
      if (f.vrw_mps_per_rts > 0) vrw.push_back(f.vrw_mps_per_rts / kMicroG);
  if (!arw.empty())
    noise.gyro_arw_dpsh = median(arw);
  else
    notes.push_back("no inner run in the capture: the gyro random walk is the station's");
  if (!vrw.empty())
    noise.accel_vrw_ug_rhz = median(vrw);
  else
    notes.push_back("no outer flip in the capture: the velocity random walk is the station's");
  return noise;
}

std::optional<double> min_detectable_nonlinearity_s(const GyroEncoderResult& result,
                                                    const GyroEncoderOptions& options,
                                                    double power) {
  if (result.events.empty()) return std::nullopt;
  const auto [lo, hi] = std::minmax_element(
      result.events.begin(), result.events.end(),
      [](const InnerEvent& a, const InnerEvent& b) { return a.rate_dps < b.rate_dps; });
  const double w_lo = lo->rate_dps, w_hi = hi->rate_dps;
  if (!(w_hi > w_lo)) return std::nullopt;
  // Noise-free stairs of an apparent delay growing linearly with the rate: the linearity check's
  // own chi^2 of them is the non-centrality it adds, proportional to the pattern's size squared.
  GyroEncoderResult pattern = result;
  for (InnerEvent& e : pattern.events)
    e.stair_deg = 2 * e.rate_dps * kPatternDelayS * (e.rate_dps - w_lo) / (w_hi - w_lo);
  fit_across_rates(pattern, options);
  if (!pattern.linearity_checked || !(pattern.chi2 > 0)) return std::nullopt;
  // The chi^2 beyond which `linear` is false, and the non-centrality that exceeds it with the
  // power.
  namespace bm = boost::math;
  const double dof = pattern.dof;
  const double critical = bm::quantile(bm::complement(bm::chi_squared(dof), options.min_p_value));
  const double lambda =
      bm::non_central_chi_squared::find_non_centrality(bm::complement(dof, critical, power));
  return kPatternDelayS * std::sqrt(lambda / pattern.chi2);
}

PrecisionPrediction predict_precision(const SchemeGeometry& geometry, const UnitNoise& noise,
                                      const AnalysisOptions& options) {
  return predict_precision(std::span(&geometry, 1), noise, options);
}

PrecisionPrediction predict_precision(std::span<const SchemeGeometry> phase, const UnitNoise& noise,
                                      const AnalysisOptions& options) {
  const AnalysisOptions assumed = with_noise(options, noise);
  const GeometrySeries g = geometry_series(phase);
  const AnalysisResult a = analyze_series(g.series, assumed);
  PrecisionPrediction p;
  p.blocks = static_cast<int>(g.block_start_s.size());
  for (const SchemeGeometry& piece : phase) p.rig_time_s += piece.duration_s();
  read_gyro_encoder(a.gyro_encoder, a.gyro_encoder_reason, assumed.gyro_encoder, p);
  read_gyro_accel(a.gyro_accel, a.gyro_accel_reason, p);
  return p;
}

std::vector<PrecisionPrediction> predict_blocks(const SchemeGeometry& geometry, int max_blocks,
                                                const UnitNoise& noise,
                                                const AnalysisOptions& options) {
  if (max_blocks < 1) throw InputError("precision plan: max_blocks must be >= 1");
  SchemeGeometry one = geometry;
  one.blocks = 1;
  std::vector<PrecisionPrediction> out{predict_precision(one, noise, options)};
  if (max_blocks == 1) return out;
  const AnalysisOptions assumed = with_noise(options, noise);
  SchemeGeometry some = geometry;
  some.blocks = std::min(max_blocks, 3);  // first, middle, last
  const GeometrySeries g = geometry_series(std::span(&some, 1));
  const AnalysisResult a = analyze_series(g.series, assumed);
  const std::vector<BlockEvents> parts = split_by_block(a, g.block_start_s);
  const double gravity = a.gyro_accel ? a.gyro_accel->gravity_mps2 : 0.0;
  for (int k = 2; k <= max_blocks; ++k) {
    PrecisionPrediction p = combine(parts, k, gravity, assumed);
    one.blocks = k;
    p.rig_time_s = one.duration_s();
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace hilt::estimation
