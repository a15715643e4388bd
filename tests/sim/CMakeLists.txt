hilt_test(sim_tests
  SOURCES
    axis_profile_test.cpp
    turntable_model_test.cpp
    site_test.cpp
    gimbal_model_test.cpp
    encoder_model_test.cpp
    true_motion_test.cpp
    nav_computer_test.cpp
    world_test.cpp
    capture_program_test.cpp
    sim_options_test.cpp
    unit_stream_server_test.cpp
    unit_stream_drills_test.cpp
  LIBS hilt::sim nlohmann_json::nlohmann_json
  LABELS unit)

# `hilt sim` as a process over a real pty and loopback TCP.
hilt_test(sim_cli_tests SOURCES cmd_sim_test.cpp LIBS hilt::sim LABELS cli RUNS_HILT TIMEOUT 120)
# hilt sim's unit lines take one host at a time; hilt, refused, names the line in use.
hilt_test(sim_unit_line_test SOURCES unit_line_test.cpp LIBS hilt::rins_io LABELS cli RUNS_HILT
  TIMEOUT 120)
