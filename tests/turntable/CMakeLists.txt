hilt_test(word_codec_test SOURCES word_codec_test.cpp LIBS hilt::turntable)
hilt_test(attitude_test SOURCES attitude_test.cpp LIBS hilt::turntable)
hilt_test(turntable_server_test SOURCES turntable_server_test.cpp
  LIBS hilt::turntable hilt::sim PkgConfig::MODBUS)
hilt_test(modbus_turntable_test SOURCES modbus_turntable_test.cpp
  LIBS hilt::turntable hilt::sim util)
