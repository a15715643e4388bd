# hilt (executable): main and one file per command.
add_executable(hilt
  main.cpp
  command.cpp
  cmd_analyze.cpp
  cmd_capture.cpp
  cmd_db.cpp
  cmd_decode.cpp
  cmd_export.cpp
  cmd_history.cpp
  cmd_plan.cpp
  cmd_report.cpp
  cmd_run.cpp
  cmd_serve.cpp
  cmd_show.cpp
  cmd_sim.cpp
  cmd_sync.cpp
  cmd_trend.cpp
  cmd_turntable.cpp
  sim_options.cpp
  controller_drill_options.cpp
  unit_drill_options.cpp
)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::sim
  hilt::turntable
  hilt::turntable_sim
  hilt::estimation
  hilt::db
  hilt::fleet
  hilt::station
  hilt::report
  hilt::run
  hilt::panel
  hilt::terminal
  nlohmann_json::nlohmann_json
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)
# Where README and scripts/dev say it is: build/<preset>/harness/hilt.
set_target_properties(hilt PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/harness)
