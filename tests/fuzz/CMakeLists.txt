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
# The panel's server is written with C++20 coroutines (Boost.Asio's awaitable). Boost 1.74's Asio
# sees them in clang only through the Coroutines TS macro, which clang 14 does not set in C++20
# (it has the standard ones): say so for the panel, in this clang-only build. Clang 14's UBSan
# `function` check cannot emit its data for coroutine frames ("Cannot represent a difference
# across sections"): the panel is built without that one check (every other stays on).
target_compile_definitions(hilt_panel PUBLIC BOOST_ASIO_HAS_CO_AWAIT=1)
target_compile_options(hilt_panel PRIVATE -fno-sanitize=function)
hilt_fuzz_target(procedure_yaml_fuzz SOURCES procedure_yaml_fuzz.cpp LIBS hilt::procedures)
hilt_fuzz_target(panel_http_fuzz SOURCES panel_http_fuzz.cpp LIBS hilt::panel Threads::Threads)
hilt_fuzz_target(panel_ws_fuzz SOURCES panel_ws_fuzz.cpp LIBS hilt::panel Threads::Threads)
hilt_fuzz_target(acl_reply_fuzz SOURCES acl_reply_fuzz.cpp LIBS hilt::turntable spdlog::spdlog fmt::fmt Threads::Threads)
hilt_fuzz_target(rins_mb_window_fuzz SOURCES rins_mb_window_fuzz.cpp LIBS hilt::rins_io)
