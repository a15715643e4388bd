# hilt::fleet: replication of the station's finished runs to a central PostgreSQL (libpq), the
# central schema and its migrations, and the fleet's queries (history, trend). libpq stays here.
hilt_library(fleet SOURCES
  fleet_target.cpp
  pg.cpp
  central_schema.cpp
  sync.cpp
  fleet_roles.cpp
  fleet_queries.cpp
)
# libpq is PRIVATE: its header never reaches the users of hilt::fleet (pg.hpp declares its handles).
target_link_libraries(hilt_fleet PUBLIC hilt::db
                      PRIVATE PkgConfig::LIBPQ nlohmann_json::nlohmann_json)
