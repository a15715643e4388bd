hilt_test(rins_io_tests
  SOURCES codec_test.cpp stream_parser_test.cpp capture_reader_test.cpp
  LIBS hilt::rins_io)
