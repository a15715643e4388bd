# hilt::report: the self-contained HTML run report and its SVG plots, drawn from the estimation
# library's own series, segmentation and results (one parse of each capture).
hilt_library(report SOURCES
  svg_plot.cpp
  report_html.cpp
  report_capture.cpp
  report_plots.cpp
  report_sections.cpp
  report.cpp
  atomic_file.cpp
  batch_report.cpp
  trend_chart.cpp
  junit.cpp
  measurement_text.cpp
  record_formats.cpp
  trend_formats.cpp
  fleet_formats.cpp
)
target_link_libraries(hilt_report PUBLIC hilt::core hilt::db hilt::fleet hilt::estimation
  PRIVATE Threads::Threads nlohmann_json::nlohmann_json)
