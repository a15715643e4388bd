# hilt::turntable: the Turntable interface, register maps (data), the 32-bit word codec, attitude
# kinematics, station limits, the Modbus backend (libmodbus), the in-process sim backend and the
# simulated table's Modbus TCP server.
hilt_library(turntable SOURCES
  register_map.cpp
  word_codec.cpp
  limits.cpp
  modbus_config.cpp
  attitude.cpp
)
target_link_libraries(hilt_turntable PUBLIC hilt::core Eigen3::Eigen PRIVATE fmt::fmt)
