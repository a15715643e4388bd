# hilt::terminal: the command line's face of a run (progress and log lines, the verdict table, exit
# codes) and the defaults a command line falls back on ($HILT_DB, $HILT_FLEET_URL, $USER). A library
# of its own so that tests render a run exactly as `hilt run` does.
hilt_library(terminal SOURCES defaults.cpp progress_display.cpp run_output.cpp)
target_link_libraries(hilt_terminal PUBLIC hilt::run hilt::fleet hilt::report hilt::procedures hilt::core)
