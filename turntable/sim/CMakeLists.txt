# hilt::turntable_sim: the simulated turntable (in-process) and the TT-MB-1 Modbus server of
# `hilt sim`, beside the client library and not inside it (as ros2_control keeps
# mock_components beside hardware_interface).
hilt_library(turntable_sim SOURCES sim_turntable.cpp turntable_server.cpp acl_server.cpp)
target_link_libraries(hilt_turntable_sim
  PUBLIC hilt::turntable hilt::sim
  PRIVATE PkgConfig::MODBUS Boost::headers spdlog::spdlog fmt::fmt Threads::Threads)
