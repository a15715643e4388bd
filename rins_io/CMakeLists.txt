# hilt::rins_io: ICD RINS-SER-1 codec, stream parser, links, capture files, command client.
hilt_library(rins_io SOURCES
  codec.cpp
  stream_parser.cpp
  nav_sample.cpp
  capture_reader.cpp
  capture_writer.cpp
  link_spec.cpp
  serial_link.cpp
  tcp_link.cpp
  link_receiver.cpp
  command_client.cpp
)
# Asio stays private to rins_io's .cpp files (pimpl); the sidecar and stats use nlohmann-json.
target_link_libraries(hilt_rins_io
  PUBLIC hilt::core nlohmann_json::nlohmann_json
  PRIVATE Boost::headers Threads::Threads)
