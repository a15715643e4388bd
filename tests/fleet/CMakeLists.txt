# hilt::fleet against a real PostgreSQL 15 started by the test binary (one server for all of its
# tests, so the binary runs as one ctest test: initdb alone takes seconds). Kind: integration
# (hilt against software it did not write); run alone with `ctest --preset default -R fleet_tests`.
hilt_test(fleet_tests
  SOURCES fleet_server.cpp local_station.cpp
          fleet_target_test.cpp central_schema_test.cpp sync_test.cpp queries_test.cpp
          cli_test.cpp roles_test.cpp
  LIBS hilt::fleet nlohmann_json::nlohmann_json
  LABELS integration
  RUNS_HILT
  ONE_PROCESS
  TIMEOUT 600)
