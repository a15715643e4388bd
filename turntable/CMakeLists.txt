# hilt::turntable: the Turntable interface, register maps (data), the 32-bit word codec, attitude
# kinematics, station limits, the one fault check and "move is done" rule, the stop guard and the
# Modbus client (over hilt::modbus), the ACL client and its keeper. The simulated table and its Modbus server are the separate target in
# sim/.
hilt_library(turntable SOURCES
  register_map.cpp
  word_codec.cpp
  limits.cpp
  attitude.cpp
  faults.cpp
  in_position.cpp
  safe_stop.cpp
  modbus_turntable.cpp
  acl_link.cpp
  acl_reply.cpp
  acl_keeper.cpp
  acl_turntable.cpp
)
target_link_libraries(hilt_turntable
  PUBLIC hilt::core hilt::modbus Eigen3::Eigen
  PRIVATE PkgConfig::MODBUS Boost::headers spdlog::spdlog fmt::fmt Threads::Threads)
add_subdirectory(sim)
