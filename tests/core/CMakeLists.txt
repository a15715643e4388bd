hilt_test(core_tests SOURCES sha256_test.cpp LIBS hilt::core LABELS unit)
