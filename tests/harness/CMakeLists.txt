find_package(PNG REQUIRED)  # decodes the Chromium screenshot in report_html_test
hilt_test(svg_plot_test SOURCES svg_plot_test.cpp LIBS hilt::report)
hilt_test(report_html_test SOURCES report_html_test.cpp LIBS hilt::report PNG::PNG)
hilt_test(report_capture_test SOURCES report_capture_test.cpp LIBS hilt::report)
hilt_test(report_plots_test SOURCES report_plots_test.cpp LIBS hilt::report)
