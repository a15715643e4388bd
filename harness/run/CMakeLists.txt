# hilt::run: the one run engine behind `hilt run` (and every other face): rigs, recording,
# progress. A library so that the integration tests and the benchmark drive the same code.
hilt_library(run SOURCES
  analysis.cpp
  batch_rigs.cpp
  db_recorder.cpp
  fleet_after_run.cpp
  hardware_rig.cpp
  run_job.cpp
  shared_turntable.cpp
  sim_rig.cpp
  station_turntable.cpp
)
target_link_libraries(hilt_run PUBLIC hilt::procedures hilt::db hilt::fleet hilt::sim hilt::turntable
                      hilt::turntable_sim hilt::estimation hilt::rins_io hilt::station)
