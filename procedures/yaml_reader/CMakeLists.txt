# hilt::yaml_reader: the one reader of YAML input files (procedure files here, station files in
# harness/station/): every problem with FILE:LINE:COL, worded one way. Its own target so that
# hilt::station links a YAML reader and not the step engine.
hilt_library(yaml_reader SOURCES yaml_reader.cpp)
target_link_libraries(hilt_yaml_reader PUBLIC hilt::core yaml-cpp PRIVATE fmt::fmt)
