cmake_minimum_required(VERSION 3.25)
project(hilt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HILT_BUILD_TESTS "Build the tests" ON)
option(HILT_BUILD_BENCH "Build the benchmarks" ON)
option(HILT_FUZZ "Build the libFuzzer targets (clang only)" OFF)

# Rebuilds are cheaper with ccache when the machine has it (optional; CI needs none).
find_program(HILT_CCACHE ccache)
if(HILT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HILT_CCACHE})
endif()

# The fuzz preset instruments every library for libFuzzer's coverage and ASan + UBSan, so that a
# target linking a room (the station reader, the panel's handlers) is fuzzed inside it too.
if(HILT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(HiltHelpers)

# Third-party dependencies: Debian 12 packages only (see DEVELOPERS.md).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1.6)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq>=15)

# Software identity recorded with every run.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE HILT_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT HILT_GIT_HASH)
  set(HILT_GIT_HASH "unknown")
endif()

# Libraries, in dependency order (see docs/architecture.md).
add_subdirectory(core)
add_subdirectory(modbus)
add_subdirectory(rins_io)
add_subdirectory(sim)
add_subdirectory(turntable)
add_subdirectory(estimation)
add_subdirectory(db)
add_subdirectory(procedures)
add_subdirectory(harness)

# The reference captures the tests and benchmarks read: carried in the repository, extracted into
# the build tree (cmake/HiltHelpers.cmake).
if(HILT_BUILD_TESTS OR HILT_BUILD_BENCH)
  set(HILT_SAMPLES_DIR ${PROJECT_BINARY_DIR}/reference-samples)
  hilt_extract_reference_samples(${PROJECT_SOURCE_DIR}/tests/data/reference-samples.tar.xz
                                 ${HILT_SAMPLES_DIR})
endif()
if(HILT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HILT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(HILT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
