# libFuzzer targets (preset `fuzz`, clang only; every library is instrumented there, see the top
# CMakeLists.txt). Seed corpora are in tests/fuzz/corpus/<target>/; scripts/fuzz-all builds and runs
# each target for a given time (docs/fuzzing.md). One target, e.g.:
#   build/fuzz/tests/fuzz/stream_parser_fuzz -max_len=4096 -max_total_time=600 CORPUS_DIR
function(hilt_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  hilt_warnings(${name})
endfunction()

hilt_fuzz_target(stream_parser_fuzz SOURCES stream_parser_fuzz.cpp LIBS hilt::rins_io)
hilt_fuzz_target(link_spec_fuzz SOURCES link_spec_fuzz.cpp LIBS hilt::rins_io)
hilt_fuzz_target(station_yaml_fuzz SOURCES station_yaml_fuzz.cpp LIBS hilt::station)
hilt_fuzz_target(modbus_reply_fuzz SOURCES modbus_reply_fuzz.cpp
  LIBS hilt::rins_io hilt::turntable Threads::Threads)
