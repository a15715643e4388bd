#include "harness/cli/sim_options.hpp"

namespace hilt::cli {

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
  sub.add_option("--sim-encoder-delay-per-dps", sim.encoder_delay_per_dps_s,
                 "simulated unit: inner encoder latency growing with the rate, s per deg/s (a "
                 "stair not proportional to the rate)")
      ->check(CLI::Range(-1e-4, 1e-4));
  sub.add_option("--sim-gyro-arw", sim.gyro_arw_dpsh,
                 "simulated unit: gyro angle random walk, deg/sqrt(h) (default 0.0005)")
      ->check(CLI::Range(0.0, 10.0));
  sub.add_option("--sim-accel-vrw", sim.accel_vrw_ug_rhz,
                 "simulated unit: accelerometer velocity random walk, ug/sqrt(Hz) (default 5)")
      ->check(CLI::Range(0.0, 1e4));
  sub.add_option("--sim-table-zero-error", sim.table_zero_error_deg,
                 "simulated rig: the table zero's true azimuth minus the station's, deg (to "
                 "rehearse a wrong station file)");
  sub.add_option("--sim-time-scale", time_scale,
                 "simulated rig: pace the virtual time at X times real time (0, the default: as "
                 "fast as it computes)")
      ->check(CLI::Range(0.0, 1e6));
}

}  // namespace hilt::cli
