# The harness is an executable; its units are compiled into their tests.
hilt_test(station_test SOURCES station_test.cpp ${PROJECT_SOURCE_DIR}/harness/station.cpp
  LIBS hilt::turntable yaml-cpp fmt::fmt)
# Runs the hilt executable against the simulated table's Modbus server.
hilt_test(cmd_turntable_test SOURCES cmd_turntable_test.cpp
  LIBS hilt::turntable hilt::sim nlohmann_json::nlohmann_json)
add_dependencies(cmd_turntable_test hilt)
# Runs hilt sim with its Modbus server and reads the unit's NAV frames.
hilt_test(cmd_sim_modbus_test SOURCES cmd_sim_modbus_test.cpp
  LIBS hilt::turntable hilt::rins_io)
add_dependencies(cmd_sim_modbus_test hilt)
