# Warnings per target, not in CMAKE_CXX_FLAGS.
function(hilt_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# hilt_library(NAME SOURCES ...): hilt_NAME with alias hilt::NAME, include root = repo root,
# so headers are included as "rins_io/codec.hpp".
function(hilt_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(hilt_${name} ${ARG_SOURCES})
  add_library(hilt::${name} ALIAS hilt_${name})
  target_include_directories(hilt_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(hilt_${name} PUBLIC cxx_std_20)
  hilt_warnings(hilt_${name})
endfunction()

# hilt_test(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT S] [ONE_PROCESS]): one gtest
# executable, each test discovered by CTest; ONE_PROCESS registers the executable as one CTest
# test instead (for tests that share an expensive fixture, e.g. a PostgreSQL server).
# Tests get HILT_SAMPLES_DIR and HILT_SOURCE_DIR as compile definitions.
function(hilt_test name)
  cmake_parse_arguments(ARG "ONE_PROCESS" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HILT_SAMPLES_DIR="${HILT_SAMPLES_DIR}"
    HILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HILT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  hilt_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
  endif()
endfunction()

# hilt_bench(NAME SOURCES ... LIBS ...): a Google Benchmark program.
function(hilt_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE HILT_SAMPLES_DIR="${HILT_SAMPLES_DIR}")
  hilt_warnings(${name})
endfunction()
