# hilt::core: the project error types and small utilities every library shares.
hilt_library(core SOURCES sha256.cpp stop_signals.cpp)
