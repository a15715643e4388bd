#include "harness/cli/sim_options.hpp"

#include <array>
#include <cmath>
#include <optional>

#include "core/error.hpp"

namespace hilt::cli {

namespace {

// One per-unit option: its flag, help, range, and where its value goes.
struct UnitOption {
  const char* flag;
  const char* help;
  double low, high;
  void (*set)(sim::SimOptions&, double);
};

constexpr std::array<UnitOption, 10> kSimUnitOptions = {{
    {"--sim-encoder-delay", "simulated unit: gyro-encoder asynchrony dt_ge, s (default 3.5e-4)",
     -0.01, 0.01, [](sim::SimOptions& o, double v) { o.encoder_delay_s = v; }},
    {"--sim-accel-delay", "simulated unit: gyro-accelerometer asynchrony dt_ga, s (default 5.2e-4)",
     -0.01, 0.01, [](sim::SimOptions& o, double v) { o.accel_delay_s = v; }},
    {"--sim-hysteresis", "simulated unit: inner encoder hysteresis (forward minus backward), deg",
     -1.0, 1.0, [](sim::SimOptions& o, double v) { o.hysteresis_deg = v; }},
    {"--sim-seed", "simulated unit: noise seed (default 1; socket k of a batch: seed + k)", 0, 1e18,
     [](sim::SimOptions& o, double v) { o.seed = static_cast<std::uint64_t>(v); }},
    {"--sim-bit-error-rate", "simulated link: bit error rate", 0.0, 1e-2,
     [](sim::SimOptions& o, double v) { o.bit_error_rate = v; }},
    {"--sim-frame-drop-rate", "simulated link: fraction of NAV frames dropped", 0.0, 0.5,
     [](sim::SimOptions& o, double v) { o.frame_drop_rate = v; }},
    {"--sim-encoder-delay-per-dps",
     "simulated unit: inner encoder latency growing with the rate, s per deg/s (a stair not "
     "proportional to the rate)",
     -1e-4, 1e-4, [](sim::SimOptions& o, double v) { o.encoder_delay_per_dps_s = v; }},
    {"--sim-gyro-arw", "simulated unit: gyro angle random walk, deg/sqrt(h) (default 0.0005)", 0.0,
     10.0, [](sim::SimOptions& o, double v) { o.gyro_arw_dpsh = v; }},
    {"--sim-accel-vrw",
     "simulated unit: accelerometer velocity random walk, ug/sqrt(Hz) (default 5)", 0.0, 1e4,
     [](sim::SimOptions& o, double v) { o.accel_vrw_ug_rhz = v; }},
    {"--sim-table-zero-error",
     "simulated rig: the table zero's true azimuth minus the station's, deg (to rehearse a wrong "
     "station file)",
     -360.0, 360.0, [](sim::SimOptions& o, double v) { o.table_zero_error_deg = v; }},
}};
constexpr std::size_t kSeedOption = 3;

double parse_value(const UnitOption& option, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw InputError(std::string(option.flag) + " " + text + ": not a number");
  if (v < option.low || v > option.high)
    throw InputError(std::string(option.flag) + " " + text + ": must be within [" +
                     std::to_string(option.low) + ", " + std::to_string(option.high) + "]");
  if (&option == &kSimUnitOptions[kSeedOption] && v != std::floor(v))
    throw InputError(std::string(option.flag) + " " + text + ": a seed is a whole number");
  return v;
}

}  // namespace

void add_sim_options(CLI::App& sub, SimOptionLists& lists, double& time_scale) {
  lists.values.assign(kSimUnitOptions.size(), {});
  for (std::size_t i = 0; i < kSimUnitOptions.size(); ++i) {
    sub.add_option(kSimUnitOptions[i].flag, lists.values[i],
                   std::string(kSimUnitOptions[i].help) + "; a comma list: one per socket")
        ->delimiter(',');
  }
  sim::SimOptions& sim = lists.all;
  sub.add_option("--sim-encoder-harmonic", sim.encoder_harmonic,
                 "simulated unit: inner encoder first-harmonic error DEG[,PHASE_DEG] (every unit)")
      ->delimiter(',')
      ->expected(1, 2);
  sub.add_flag("--sim-ideal", sim.ideal,
               "simulated unit: every sensor error off (only the delays and quantisation)");
  sub.add_option("--sim-time-scale", time_scale,
                 "simulated rig: pace the virtual time at X times real time (0, the default: as "
                 "fast as it computes)")
      ->check(CLI::Range(0.0, 1e6));
}

std::vector<sim::SimOptions> simulated_units(const SimOptionLists& lists) {
  std::size_t n = 1;
  const char* longest = nullptr;
  for (std::size_t i = 0; i < lists.values.size(); ++i) {
    const std::size_t k = lists.values[i].size();
    if (k <= 1) continue;
    if (n > 1 && k != n)
      throw InputError(std::string(kSimUnitOptions[i].flag) + " gives " + std::to_string(k) +
                       " values and " + longest + " " + std::to_string(n) +
                       ": give one value (every unit) or one per socket");
    n = k;
    longest = kSimUnitOptions[i].flag;
  }
  std::vector<sim::SimOptions> units(n, lists.all);
  for (std::size_t i = 0; i < lists.values.size(); ++i) {
    const std::vector<std::string>& values = lists.values[i];
    for (std::size_t u = 0; u < n && !values.empty(); ++u) {
      const double v = parse_value(kSimUnitOptions[i], values.size() == 1 ? values[0] : values[u]);
      kSimUnitOptions[i].set(units[u], v);
    }
  }
  // One seed for a batch: S, S+1, ... (no two units of a batch draw the same noise).
  if (n > 1 && lists.values[kSeedOption].size() <= 1)
    for (std::size_t u = 0; u < n; ++u) units[u].seed = units[0].seed + u;
  return units;
}

}  // namespace hilt::cli
