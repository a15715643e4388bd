# hilt (executable): CLI, station files, run orchestration, reports.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/harness/version.hpp @ONLY)

# The run report (report engineer): a small library so that the tests link the same code as hilt.
hilt_library(report SOURCES
  svg_plot.cpp
  report_html.cpp
  report_capture.cpp
  report_plots.cpp
  report.cpp
)
target_include_directories(hilt_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt_report PUBLIC hilt::core hilt::rins_io hilt::db)
# The plots show the estimation library's events and fits when it is built (its target exists
# once estimation/ lands); without it they show the report's own display fits and say so.
if(TARGET hilt::estimation)
  target_sources(hilt_report PRIVATE report_estimation.cpp)
  target_link_libraries(hilt_report PUBLIC hilt::estimation)
  target_compile_definitions(hilt_report PUBLIC HILT_REPORT_WITH_ESTIMATION=1)
endif()

add_executable(hilt
  main.cpp
  command.cpp
  cmd_history.cpp
  cmd_show.cpp
  cmd_export.cpp
  cmd_db.cpp
  cmd_turntable.cpp
  station.cpp
  cmd_report.cpp
  cmd_capture.cpp
  cmd_decode.cpp
  cmd_sim.cpp
  cmd_analyze.cpp
)
target_include_directories(hilt PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::db
  hilt::turntable
  yaml-cpp
  nlohmann_json::nlohmann_json
  hilt::report
  hilt::sim
  hilt::estimation
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)

# hilt::run: the run orchestration of `hilt run` (harness/run/), a library so that the integration
# tests and the benchmark drive the same code as the command.
# Built once the parts it integrates are on the branch (sim, turntable, estimation, db, station).
if(TARGET hilt_sim AND TARGET hilt_turntable AND TARGET hilt_estimation AND TARGET hilt_db
   AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/station.cpp)
hilt_library(run SOURCES
  station.cpp
  run/analysis.cpp
  run/db_recorder.cpp
  run/hardware_rig.cpp
  run/progress_display.cpp
  run/run_job.cpp
  run/signals.cpp
  run/sim_rig.cpp
)
target_include_directories(hilt_run PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt_run PUBLIC hilt::procedures hilt::db hilt::sim hilt::turntable
                      hilt::estimation hilt::rins_io yaml-cpp)
# station.cpp moves from the executable into hilt::run (the tests link it from there).
get_target_property(hilt_sources hilt SOURCES)
list(REMOVE_ITEM hilt_sources station.cpp)
set_target_properties(hilt PROPERTIES SOURCES "${hilt_sources}")
target_sources(hilt PRIVATE cmd_run.cpp)
target_link_libraries(hilt PRIVATE hilt::run)
if(TARGET hilt_report)
  target_link_libraries(hilt_run PUBLIC hilt::report)
endif()
endif()
