# hilt::rins_io: ICD RINS-SER-1 codec, stream parser, links, capture files, command client.
hilt_library(rins_io SOURCES
  codec.cpp
  stream_parser.cpp
  nav_sample.cpp
  capture_reader.cpp
)
target_link_libraries(hilt_rins_io PUBLIC hilt::core PRIVATE Boost::headers)
