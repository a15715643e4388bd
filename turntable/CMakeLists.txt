# hilt::turntable: the Turntable interface, register maps (data), the 32-bit word codec, attitude
# kinematics, station limits, safe stop, the Modbus backend (libmodbus), the in-process sim backend
# and the simulated table's Modbus server. libmodbus stays in this folder.
hilt_library(turntable SOURCES
  register_map.cpp
  word_codec.cpp
  limits.cpp
  modbus_config.cpp
  attitude.cpp
  safe_stop.cpp
  modbus_turntable.cpp
  sim_turntable.cpp
  turntable_server.cpp
)
target_link_libraries(hilt_turntable
  PUBLIC hilt::core hilt::sim Eigen3::Eigen
  PRIVATE PkgConfig::MODBUS Boost::headers spdlog::spdlog fmt::fmt Threads::Threads)
