# hilt (executable): CLI, station files, run orchestration, reports.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/harness/version.hpp @ONLY)

# hilt::report: the self-contained HTML run report (a library so that tests link the same code).
hilt_library(report SOURCES
  svg_plot.cpp
  report_html.cpp
  report_capture.cpp
  report_plots.cpp
  report_estimation.cpp
  report.cpp
)
target_include_directories(hilt_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt_report PUBLIC hilt::core hilt::rins_io hilt::db hilt::estimation)

# hilt::run: station files and the orchestration of `hilt run` (harness/run/), a library so that
# the integration tests and the benchmark drive the same code as the command.
hilt_library(run SOURCES
  station.cpp
  run/analysis.cpp
  run/db_recorder.cpp
  run/hardware_rig.cpp
  run/progress_display.cpp
  run/run_job.cpp
  run/sim_rig.cpp
)
target_include_directories(hilt_run PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt_run PUBLIC hilt::procedures hilt::db hilt::sim hilt::turntable
                      hilt::estimation hilt::rins_io hilt::report yaml-cpp)

add_executable(hilt
  main.cpp
  command.cpp
  cmd_analyze.cpp
  cmd_capture.cpp
  cmd_db.cpp
  cmd_decode.cpp
  cmd_export.cpp
  cmd_history.cpp
  cmd_report.cpp
  cmd_run.cpp
  cmd_show.cpp
  cmd_sim.cpp
  cmd_turntable.cpp
)
target_include_directories(hilt PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::sim
  hilt::turntable
  hilt::estimation
  hilt::db
  hilt::report
  hilt::run
  yaml-cpp
  nlohmann_json::nlohmann_json
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)
