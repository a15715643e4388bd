hilt_test(word_codec_test SOURCES word_codec_test.cpp LIBS hilt::turntable LABELS unit)
hilt_test(attitude_test SOURCES attitude_test.cpp LIBS hilt::turntable LABELS unit)
hilt_test(turntable_server_test SOURCES turntable_server_test.cpp
  LIBS hilt::turntable_sim PkgConfig::MODBUS LABELS unit)
hilt_test(modbus_turntable_test SOURCES modbus_turntable_test.cpp
  LIBS hilt::turntable_sim util LABELS unit)
hilt_test(sim_turntable_test SOURCES sim_turntable_test.cpp LIBS hilt::turntable_sim LABELS unit)
hilt_test(safe_stop_test SOURCES safe_stop_test.cpp LIBS hilt::turntable_sim LABELS unit)
hilt_test(in_position_test SOURCES in_position_test.cpp LIBS hilt::turntable_sim LABELS unit)
hilt_test(controller_drills_test SOURCES controller_drills_test.cpp LIBS hilt::turntable_sim
  LABELS unit)
# pymodbus (software hilt did not write) drives the simulated table: kind integration.
hilt_test(third_party_client_test SOURCES third_party_client_test.cpp LIBS hilt::turntable_sim
  LABELS integration)
# AclTurntable against hilt's simulated ACL controller over loopback TCP and ptys.
hilt_test(acl_turntable_test SOURCES acl_turntable_test.cpp LIBS hilt::turntable_sim LABELS unit)
