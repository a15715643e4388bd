hilt_test(rins_io_tests
  SOURCES codec_test.cpp stream_parser_test.cpp capture_reader_test.cpp link_spec_test.cpp
          serial_link_test.cpp tcp_link_test.cpp
          command_client_test.cpp capture_writer_test.cpp
          link_pump_test.cpp unit_commands_test.cpp counter_continuity_test.cpp read_pacer_test.cpp
          modbus_window_test.cpp
  LIBS hilt::rins_io util
  LABELS unit)
# The RINS-MB-1 unit link against the simulated unit's Modbus server (loopback TCP, a pty).
hilt_test(modbus_unit_link_test SOURCES modbus_unit_link_test.cpp
  LIBS hilt::rins_io hilt::sim PkgConfig::MODBUS LABELS unit)
# End-to-end tests of `hilt capture` and `hilt decode`: they run the hilt binary.
hilt_test(rins_io_cli_tests
  SOURCES decode_command_test.cpp capture_command_test.cpp
  LIBS hilt::rins_io
  LABELS cli RUNS_HILT)
