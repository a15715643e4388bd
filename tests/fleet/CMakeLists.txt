# hilt::fleet against a real PostgreSQL 15 started by the test binary (one server for all of its
# tests, so the binary runs as one ctest test: initdb alone takes seconds). Label fleet.
hilt_test(fleet_tests
  SOURCES fleet_server.cpp local_station.cpp ../support/postgres_server.cpp
          fleet_target_test.cpp central_schema_test.cpp sync_test.cpp queries_test.cpp
          cli_test.cpp
  LIBS hilt::fleet nlohmann_json::nlohmann_json
  LABELS fleet integration
  ONE_PROCESS
  TIMEOUT 600)
add_dependencies(fleet_tests hilt)
