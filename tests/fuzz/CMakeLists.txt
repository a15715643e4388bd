# libFuzzer targets (preset `fuzz`, clang only). The parser's sources are compiled into the target
# so that libFuzzer sees their coverage. Run, e.g.:
#   build/fuzz/tests/fuzz/stream_parser_fuzz -max_len=4096 -max_total_time=600 CORPUS_DIR
add_executable(stream_parser_fuzz
  stream_parser_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/rins_io/stream_parser.cpp
  ${PROJECT_SOURCE_DIR}/rins_io/codec.cpp)
target_include_directories(stream_parser_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(stream_parser_fuzz PRIVATE Boost::headers)
target_compile_options(stream_parser_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(stream_parser_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
hilt_warnings(stream_parser_fuzz)
