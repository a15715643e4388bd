hilt_test(rins_io_tests
  SOURCES codec_test.cpp stream_parser_test.cpp capture_reader_test.cpp link_spec_test.cpp
          serial_link_test.cpp tcp_link_test.cpp
          command_client_test.cpp capture_writer_test.cpp
  LIBS hilt::rins_io util)
