hilt_test(core_tests
  SOURCES sha256_test.cpp angles_test.cpp stop_signals_test.cpp diagnostics_test.cpp verdict_test.cpp
  LIBS hilt::core LABELS unit)
