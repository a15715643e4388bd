# End-to-end tests of hilt run: in-process simulated rig, and `hilt sim` behind real links.
hilt_test(integration_sim_run_test SOURCES sim_run_test.cpp LIBS hilt::terminal LABELS integration)
# Batches: several simulated units on one table, one run each (docs/batch.md).
hilt_test(integration_batch_run_test SOURCES batch_run_test.cpp LIBS hilt::run
  nlohmann_json::nlohmann_json LABELS integration RUNS_HILT)
# A batch against hilt sim --units 3 behind real links: a line cut on one socket.
hilt_test(integration_hilt_sim_batch_test SOURCES hilt_sim_batch_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 300)
# Drives the hilt executable (hilt sim, hilt run) as separate processes.
hilt_test(integration_hilt_sim_run_test SOURCES hilt_sim_run_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 600)
# hilt run as a process receiving SIGINT (inherited ignored) and SIGTERM in the middle of a run.
hilt_test(integration_hilt_run_signal_test SOURCES hilt_run_signal_test.cpp LIBS hilt::db
  LABELS integration RUNS_HILT)
# A Modbus unit (RINS-MB-1) end to end: hilt sim, hilt capture and hilt run as processes.
hilt_test(integration_hilt_modbus_unit_test SOURCES hilt_modbus_unit_test.cpp
  LIBS hilt::station hilt::rins_io hilt::db LABELS integration RUNS_HILT TIMEOUT 600)
# Acceptance 1.1 against 1.0 over seeds (HILT_ACCURACY_SEEDS=20 for the full 20 of docs/procedures.md).
hilt_test(integration_acceptance_versions_test SOURCES acceptance_versions_test.cpp LIBS hilt::run
  LABELS accuracy TIMEOUT 1800)
# The fault-drill matrix: each simulated controller drill x a ci-acceptance run (docs/turntable.md).
hilt_test(integration_drill_matrix_test SOURCES drill_matrix_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 300)
# A Modbus unit that fails mid-scheme (exception 4, silence): the run aborts, the table stops.
hilt_test(integration_modbus_unit_drill_test SOURCES modbus_unit_drill_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 400)
# Marginal results, JUnit XML, control-chart rules and retries, as a production line uses them.
hilt_test(integration_production_line_test SOURCES production_line_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS cli RUNS_HILT TIMEOUT 300)
# Retries by policy: hilt sim's unit line cut once mid-scheme, the scheme retried (docs/procedures.md).
hilt_test(integration_retry_drill_test SOURCES retry_drill_test.cpp
  LIBS hilt::run LABELS integration RUNS_HILT TIMEOUT 300)
# An ACL table end to end: hilt sim --tt-protocol acl, hilt turntable and hilt run as processes.
hilt_test(integration_hilt_acl_test SOURCES hilt_acl_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 300)
# The drill matrix's ACL rows: each simulated ACL controller drill x a ci-acceptance run.
hilt_test(integration_acl_drill_matrix_test SOURCES acl_drill_matrix_test.cpp LIBS hilt::run
  LABELS integration RUNS_HILT TIMEOUT 300)
# The longest tests first under ctest -j (slow_first.cmake).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/slow_first.cmake)
