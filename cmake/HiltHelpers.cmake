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

# The kinds of test, as ctest labels (DEVELOPERS.md, "Tests"): every test has exactly one.
set(HILT_TEST_KINDS unit cli integration accuracy browser)

# hilt_test(NAME SOURCES ... LIBS ... LABELS KIND [RUNS_HILT] [ONE_PROCESS] [TIMEOUT S]
#           [KIND_OF "KIND=GTEST_FILTER" ...]): one gtest executable linked with
# hilt::test_support, its tests discovered by CTest and labelled KIND. KIND_OF labels the tests
# that match a gtest filter (e.g. "cli=HiltAnalyze.*") with another kind, without splitting the
# source file. RUNS_HILT: the tests run the hilt executable, which they find as HILT_EXE and
# which is built before them. ONE_PROCESS registers the executable as one CTest test instead of
# one per gtest test (for tests that share an expensive fixture, e.g. a PostgreSQL server that
# the binary starts once). Tests also get HILT_SOURCE_DIR and HILT_BINARY_DIR.
function(hilt_test name)
  cmake_parse_arguments(ARG "RUNS_HILT;ONE_PROCESS" "TIMEOUT;LABELS" "SOURCES;LIBS;KIND_OF" ${ARGN})
  if(NOT ARG_LABELS IN_LIST HILT_TEST_KINDS)
    message(FATAL_ERROR "hilt_test(${name}): LABELS must be one of ${HILT_TEST_KINDS}")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} hilt::test_support GTest::gmock
                        GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    HILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HILT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(ARG_RUNS_HILT)
    target_compile_definitions(${name} PRIVATE HILT_EXE="$<TARGET_FILE:hilt>")
    add_dependencies(${name} hilt)
  endif()
  hilt_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${ARG_LABELS})
    return()
  endif()
  set(others "")
  foreach(kind_filter IN LISTS ARG_KIND_OF)
    string(REPLACE "=" ";" pair "${kind_filter}")
    list(GET pair 0 kind)
    list(GET pair 1 filter)
    if(NOT kind IN_LIST HILT_TEST_KINDS)
      message(FATAL_ERROR "hilt_test(${name}): KIND_OF ${kind_filter}: no kind '${kind}'")
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${filter}"
      PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${kind})
    string(APPEND others ":${filter}")
  endforeach()
  if(others)
    string(SUBSTRING "${others}" 1 -1 others)
    set(main_filter "*-${others}")
  else()
    set(main_filter "*")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${main_filter}"
    PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS ${ARG_LABELS})
endfunction()

# hilt_bench(NAME SOURCES ... LIBS ...): a Google Benchmark program.
function(hilt_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE HILT_SAMPLES_DIR="${HILT_SAMPLES_DIR}")
  hilt_warnings(${name})
endfunction()

# The reference captures of an independent ICD implementation that the tests and benchmarks
# read, carried in the repository as tests/data/reference-samples.tar.xz (tests/data/README.md)
# and extracted into the build tree: once, and again whenever the archive changes (its sha256
# is kept beside the files). Nothing outside the repository is read.
function(hilt_extract_reference_samples archive destination)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${archive})
  file(SHA256 ${archive} archive_sha256)
  set(stamp ${destination}/.extracted-from-sha256)
  if(EXISTS ${stamp})
    file(READ ${stamp} extracted_sha256)
    if(extracted_sha256 STREQUAL archive_sha256)
      return()
    endif()
  endif()
  message(STATUS "Extracting the reference samples into ${destination}")
  file(REMOVE_RECURSE ${destination})
  file(ARCHIVE_EXTRACT INPUT ${archive} DESTINATION ${destination})
  file(WRITE ${stamp} ${archive_sha256})
endfunction()
