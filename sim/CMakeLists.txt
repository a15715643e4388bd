# hilt::sim: the simulated world (site, turntable dynamics, unit gimbals, IMU, encoders, the
# unit's navigation computer). See docs/simulator.md.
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
)
target_link_libraries(hilt_sim PUBLIC hilt::core hilt::rins_io Eigen3::Eigen)
