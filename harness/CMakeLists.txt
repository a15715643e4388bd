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
  cmd_report.cpp
  cmd_capture.cpp
  cmd_decode.cpp
  cmd_sim.cpp
)
target_include_directories(hilt PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::db
  hilt::report
  hilt::sim
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)
