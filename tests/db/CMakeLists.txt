# cli_test runs the hilt executable (kind cli); the rest is in-process on real SQLite files.
hilt_test(db_tests
  SOURCES sqlite_test.cpp schema_test.cpp results_store_test.cpp
          control_rules_test.cpp
          concurrency_test.cpp crash_test.cpp cli_test.cpp
  LIBS hilt::db hilt::report nlohmann_json::nlohmann_json
  LABELS unit KIND_OF "cli=Cli.*" RUNS_HILT)
