# hilt::modbus: the one careful use of libmodbus: as a client (RAII, endpoints, error texts, the
# request helper with its recovery policy and statistics), shared by turntable/ and rins_io/,
# and the server loop of the simulated devices (sim/, turntable/sim/).
hilt_library(modbus SOURCES client.cpp server_loop.cpp)
target_link_libraries(hilt_modbus
  PUBLIC hilt::core PkgConfig::MODBUS
  PRIVATE spdlog::spdlog fmt::fmt)
