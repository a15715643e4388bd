set(HILT_PROCEDURES_TEST_LIBS hilt::procedures hilt::rins_io)
hilt_test(procedures_loader_test SOURCES loader_test.cpp LIBS ${HILT_PROCEDURES_TEST_LIBS}
  LABELS unit)
hilt_test(procedures_measurements_test SOURCES measurements_test.cpp measurement_names_test.cpp
  LIBS ${HILT_PROCEDURES_TEST_LIBS} LABELS unit)
hilt_test(procedures_scheme_timing_test SOURCES scheme_timing_test.cpp
  LIBS ${HILT_PROCEDURES_TEST_LIBS} LABELS unit)
hilt_test(procedures_engine_test SOURCES engine_test.cpp LIBS ${HILT_PROCEDURES_TEST_LIBS}
  LABELS unit)
hilt_test(procedures_yaml_reader_test SOURCES yaml_reader_test.cpp LIBS hilt::yaml_reader
  LABELS unit)
hilt_test(procedures_unit_session_test SOURCES unit_session_test.cpp
  unit_session_faults_test.cpp
  LIBS ${HILT_PROCEDURES_TEST_LIBS} nlohmann_json::nlohmann_json LABELS unit)
hilt_test(procedures_batch_parts_test SOURCES batch_parts_test.cpp LIBS ${HILT_PROCEDURES_TEST_LIBS}
  LABELS unit)
