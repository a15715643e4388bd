# hilt::sim: the simulated world (site, turntable dynamics, unit gimbals, IMU, encoders, the
# unit's navigation computer), the options that describe it (hilt sim, hilt run --sim-...), and the
# unit's stream server paced to the wall clock, and its RINS-MB-1 Modbus server. See docs/simulator.md.
hilt_library(sim SOURCES
  axis_profile.cpp
  turntable_model.cpp
  site.cpp
  gimbal_model.cpp
  true_motion.cpp
  encoder_model.cpp
  nav_computer.cpp
  world_config.cpp
  world.cpp
  capture_program.cpp
  sim_options.cpp
  raw_pty.cpp
  unit_stream_server.cpp
  unit_stream_drills.cpp
  unit_modbus_server.cpp
  paced_world.cpp
)
target_link_libraries(hilt_sim PUBLIC hilt::core hilt::rins_io Eigen3::Eigen
                      PRIVATE hilt::modbus spdlog::spdlog util Threads::Threads)
