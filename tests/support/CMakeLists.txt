# hilt::test_support: what the tests of every library share (every hilt_test links it):
#   child_process.hpp      ChildProcess, run_program, program_on_path: real executables as children
#   temp_dir.hpp           TempDir: a real temporary directory, removed at scope end
#   eventually.hpp         eventually(condition, timeout): poll instead of sleeping
#   std_errors_matcher.hpp IsWithinStdErrors(truth, stderr, k): accuracy checks that explain
#   reference_samples.hpp  the reference captures of an independent ICD implementation
#   postgres_server.hpp    PostgresServer: a real PostgreSQL 15 in a temporary directory
#   file_contents.hpp      read_bytes(), read_json(): a capture file's bytes, its sidecar
#   pymodbus.hpp           python_with_pymodbus(): the interpreter for third-party Modbus peers
add_library(hilt_test_support STATIC child_process.cpp reference_samples.cpp postgres_server.cpp)
add_library(hilt::test_support ALIAS hilt_test_support)
target_include_directories(hilt_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(hilt_test_support PUBLIC cxx_std_20)
target_link_libraries(hilt_test_support
  PUBLIC GTest::gmock GTest::gtest nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(hilt_test_support PRIVATE HILT_SAMPLES_DIR="${HILT_SAMPLES_DIR}")
hilt_warnings(hilt_test_support)

hilt_test(test_support_test SOURCES test_support_test.cpp LABELS unit)
