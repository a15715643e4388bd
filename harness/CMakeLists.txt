# hilt (executable): CLI, station files, run orchestration, reports.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/harness/version.hpp @ONLY)

add_executable(hilt
  main.cpp
  command.cpp
  cmd_history.cpp
  cmd_show.cpp
  cmd_export.cpp
  cmd_db.cpp
  cmd_turntable.cpp
  station.cpp
  cmd_capture.cpp
  cmd_decode.cpp
  cmd_sim.cpp
  cmd_analyze.cpp
)
target_include_directories(hilt PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hilt PRIVATE
  hilt::core
  hilt::rins_io
  hilt::db
  hilt::turntable
  yaml-cpp
  nlohmann_json::nlohmann_json
  hilt::sim
  hilt::estimation
  CLI11::CLI11
  spdlog::spdlog
)
hilt_warnings(hilt)
