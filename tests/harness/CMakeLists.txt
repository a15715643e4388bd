hilt_test(station_test SOURCES station_test.cpp station_units_test.cpp LIBS hilt::station fmt::fmt
          LABELS unit)
hilt_test(station_lock_test SOURCES station_lock_test.cpp LIBS hilt::station LABELS unit)
# Two terminals on one station: the second hilt run and hilt turntable refused, kill -9 frees it.
hilt_test(cmd_station_lock_test SOURCES cmd_station_lock_test.cpp
  LIBS hilt::station hilt::turntable hilt::db LABELS cli RUNS_HILT TIMEOUT 400)
# Runs the hilt executable against the simulated table's Modbus server.
hilt_test(cmd_turntable_test SOURCES cmd_turntable_test.cpp
  LIBS hilt::turntable_sim nlohmann_json::nlohmann_json LABELS cli RUNS_HILT)
# Runs hilt sim with its Modbus server and reads the unit's NAV frames.
hilt_test(cmd_sim_modbus_test SOURCES cmd_sim_modbus_test.cpp
  LIBS hilt::turntable hilt::rins_io LABELS cli RUNS_HILT)
# Test support: synthetic capture files and the headless-Chromium screenshot with its pixel counts
# (libpng decodes the PNG).
find_package(PNG REQUIRED)
add_library(hilt_report_test_support STATIC report_test_support.cpp)
target_link_libraries(hilt_report_test_support PUBLIC hilt::rins_io GTest::gtest PNG::PNG)
hilt_warnings(hilt_report_test_support)

# How the stored records read (history, show, export, sync status, numbers and limits).
hilt_test(record_formats_test SOURCES record_formats_test.cpp measurement_text_test.cpp
  LIBS hilt::report hilt::db nlohmann_json::nlohmann_json LABELS unit)
# The Chromium screenshot tests are of kind browser.
hilt_test(svg_plot_test SOURCES svg_plot_test.cpp LIBS hilt::report LABELS unit)
hilt_test(report_html_test SOURCES report_html_test.cpp LIBS hilt::report hilt_report_test_support
  LABELS unit KIND_OF "browser=*Chromium*")
hilt_test(report_capture_test SOURCES report_capture_test.cpp
  LIBS hilt::report hilt_report_test_support LABELS unit)
hilt_test(report_plots_test SOURCES report_plots_test.cpp
  LIBS hilt::report hilt_report_test_support LABELS unit)
hilt_test(report_sections_test SOURCES report_sections_test.cpp
  LIBS hilt::report hilt_report_test_support LABELS unit)
hilt_test(report_test SOURCES report_test.cpp LIBS hilt::report hilt::db hilt_report_test_support
  LABELS unit KIND_OF "browser=*Chromium*")
hilt_test(cmd_report_test SOURCES cmd_report_test.cpp LIBS hilt::report hilt::db
  LABELS cli RUNS_HILT)
# Runs `hilt plan` (and `hilt run` for a capture to take the noise from).
hilt_test(cmd_plan_test SOURCES cmd_plan_test.cpp LIBS nlohmann_json::nlohmann_json
  LABELS cli RUNS_HILT)
hilt_test(terminal_defaults_test SOURCES terminal_defaults_test.cpp LIBS hilt::terminal LABELS unit)
# JUnit XML of recorded runs, validated with xmllint against tests/data/junit.xsd.
hilt_test(junit_test SOURCES junit_test.cpp LIBS hilt::report LABELS unit)
