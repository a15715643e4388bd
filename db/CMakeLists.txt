# hilt::db: the results database (SQLite, WAL): schema and migrations, results store, queries.
hilt_library(db SOURCES
  sqlite.cpp
  schema.cpp
  process_identity.cpp
  statement_cache.cpp
  results_store.cpp
  results_store_writes.cpp
  results_store_queries.cpp
  results_store_recovery.cpp
  results_store_outbox.cpp
  results_store_trend.cpp
  trend.cpp
  control_rules.cpp
  database_check.cpp
  utc_time.cpp
  uuid.cpp
  json_records.cpp
)
# SQLite is used only inside db/ (design rule), but sqlite.hpp is included by the tests.
target_link_libraries(hilt_db PUBLIC hilt::core SQLite::SQLite3 PRIVATE nlohmann_json::nlohmann_json)
add_subdirectory(fleet)
