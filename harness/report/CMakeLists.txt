# hilt::report: the self-contained HTML run report and its SVG plots.
hilt_library(report SOURCES
  svg_plot.cpp
  report_html.cpp
  report_capture.cpp
  report_plots.cpp
  report_estimation.cpp
  report.cpp
  trend_chart.cpp
)
target_link_libraries(hilt_report PUBLIC hilt::core hilt::rins_io hilt::db hilt::estimation)
