# The harness is an executable; its units are compiled into their tests.
hilt_test(station_test SOURCES station_test.cpp ${PROJECT_SOURCE_DIR}/harness/station.cpp
  LIBS hilt::turntable yaml-cpp fmt::fmt)
