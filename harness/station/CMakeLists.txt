# hilt::station: station files (YAML): turntable map and connection, unit link, site, limits.
hilt_library(station SOURCES station.cpp register_map_reader.cpp)
target_link_libraries(hilt_station
  PUBLIC hilt::core hilt::turntable
  PRIVATE hilt::yaml_reader hilt::rins_io fmt::fmt)
