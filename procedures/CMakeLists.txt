# hilt::procedures: procedure files (YAML), validation, limits and verdicts, the step engine, the
# precision plan of a procedure.
set(HILT_PROCEDURE_FILES acceptance acceptance-1.0 characterisation ci-acceptance)
set(HILT_BUILTIN_ENTRIES "")
foreach(name IN LISTS HILT_PROCEDURE_FILES)
  set(file ${CMAKE_CURRENT_SOURCE_DIR}/files/${name}.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} text)
  string(APPEND HILT_BUILTIN_ENTRIES "      {\"${name}\", R\"hilt_yaml(${text})hilt_yaml\"},\n")
endforeach()
configure_file(builtin_procedures.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_procedures.cpp @ONLY)

hilt_library(procedures SOURCES
  measurement_names.cpp
  measurements.cpp
  limit_parser.cpp
  step_parsers.cpp
  loader.cpp
  scheme_timing.cpp
  capture_phase.cpp
  unit_session.cpp
  mounting.cpp
  table_barrier.cpp
  engine.cpp
  plan.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_procedures.cpp
)
target_link_libraries(hilt_procedures
  PUBLIC hilt::core hilt::rins_io hilt::turntable hilt::estimation
  PRIVATE hilt::yaml_reader fmt::fmt)
add_subdirectory(yaml_reader)
