#include "harness/cli/sim_options.hpp"

namespace hilt::harness {

void add_sim_options(CLI::App& sub, sim::SimOptions& sim, double& time_scale) {
  sub.add_option("--sim-encoder-delay", sim.encoder_delay_s,
                 "simulated unit: gyro-encoder asynchrony dt_ge, s (default 3.5e-4)")
      ->check(CLI::Range(-0.01, 0.01));
  sub.add_option("--sim-accel-delay", sim.accel_delay_s,
                 "simulated unit: gyro-accelerometer asynchrony dt_ga, s (default 5.2e-4)")
      ->check(CLI::Range(-0.01, 0.01));
  sub.add_option("--sim-hysteresis", sim.hysteresis_deg,
                 "simulated unit: inner encoder hysteresis (forward minus backward), deg");
  sub.add_option("--sim-encoder-harmonic", sim.encoder_harmonic,
                 "simulated unit: inner encoder first-harmonic error DEG[,PHASE_DEG]")
      ->delimiter(',')
      ->expected(1, 2);
  sub.add_option("--sim-seed", sim.seed, "simulated unit: noise seed (default 1)");
  sub.add_flag("--sim-ideal", sim.ideal,
               "simulated unit: every sensor error off (only the delays and quantisation)");
  sub.add_option("--sim-bit-error-rate", sim.bit_error_rate, "simulated link: bit error rate")
      ->check(CLI::Range(0.0, 1e-2));
  sub.add_option("--sim-frame-drop-rate", sim.frame_drop_rate,
                 "simulated link: fraction of NAV frames dropped")
      ->check(CLI::Range(0.0, 0.5));
  sub.add_option("--sim-table-zero-error", sim.table_zero_error_deg,
                 "simulated rig: the table zero's true azimuth minus the station's, deg (to "
                 "rehearse a wrong station file)");
  sub.add_option("--sim-time-scale", time_scale,
                 "simulated rig: pace the virtual time at X times real time (0, the default: as "
                 "fast as it computes)")
      ->check(CLI::Range(0.0, 1e6));
}

}  // namespace hilt::harness
