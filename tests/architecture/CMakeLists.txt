# docs/architecture.md kept true: scripts/check-architecture reads its tables and checks the
# include graph of the sources and the CMake target links against them; its own test runs it on
# small made-up trees that break each rule. Both are of kind unit. Debian's python3 first (a
# version manager's shim on PATH costs seconds per start).
find_program(HILT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HILT_PYTHON3)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  set(HILT_PYTHON3 ${Python3_EXECUTABLE})
endif()
add_test(NAME architecture.IncludesAndLinksFollowTheRooms
  COMMAND ${HILT_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check-architecture
          --root ${PROJECT_SOURCE_DIR})
add_test(NAME architecture.TheCheckNamesEachBrokenRule
  COMMAND ${HILT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture_test.py)
set_tests_properties(architecture.IncludesAndLinksFollowTheRooms
  architecture.TheCheckNamesEachBrokenRule PROPERTIES LABELS unit TIMEOUT 120)
