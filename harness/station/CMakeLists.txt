# hilt::station: station files (YAML): turntable map and connection, unit link, site, limits; the
# station lock on this host.
hilt_library(station SOURCES station.cpp station_units.cpp register_map_reader.cpp station_lock.cpp)
target_link_libraries(hilt_station
  PUBLIC hilt::core hilt::turntable hilt::rins_io
  PRIVATE hilt::yaml_reader fmt::fmt)
