# hilt::rins_io: ICD RINS-SER-1 codec, stream parser, links (serial, TCP, the RINS-MB-1 Modbus
# unit link), capture files, command client.
hilt_library(rins_io SOURCES
  codec.cpp
  crc16.cpp
  stream_parser.cpp
  nav_sample.cpp
  counter_continuity.cpp
  capture_reader.cpp
  capture_writer.cpp
  link_spec.cpp
  serial_link.cpp
  tcp_link.cpp
  rins_mb1.cpp
  modbus_unit_link.cpp
  modbus_window.cpp
  link.cpp
  unit_restart.cpp
  link_pump.cpp
  read_pacer.cpp
  unit_commands.cpp
  modbus_command_block.cpp
  command_client.cpp
)
# Asio stays private to rins_io's .cpp files (pimpl); the sidecar and stats use nlohmann-json.
target_link_libraries(hilt_rins_io
  PUBLIC hilt::core nlohmann_json::nlohmann_json
  PRIVATE hilt::modbus Boost::headers Threads::Threads spdlog::spdlog fmt::fmt)
