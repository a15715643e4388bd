# hilt (executable): CLI, station files, run orchestration, reports.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/harness/version.hpp @ONLY)

# The run report (report engineer): a small library so that the tests link the same code as hilt.
hilt_library(report SOURCES
  svg_plot.cpp
  report_html.cpp
  report_capture.cpp
  report_plots.cpp
)
target_link_libraries(hilt_report PUBLIC hilt::core hilt::rins_io)

add_executable(hilt
  main.cpp
  command.cpp
)
target_include_directories(hilt PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::report
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)
