# HiltAnalyze runs `hilt analyze` (kind cli).
hilt_test(estimation_tests
  SOURCES gravity_test.cpp segmentation_test.cpp gyro_encoder_test.cpp gyro_accel_test.cpp
          analysis_test.cpp precision_plan_test.cpp stream_breaks_test.cpp
  LIBS hilt::estimation
  LABELS unit KIND_OF "cli=HiltAnalyze.*" RUNS_HILT)
# The accuracy bars of docs/estimation.md on the simulator (label accuracy; HILT_ACCURACY_SEEDS=20 for the full
# 20-seed suites).
hilt_test(estimation_sim_tests
  SOURCES sim_accuracy_test.cpp nav_gap_sim_test.cpp
  LIBS hilt::estimation hilt::sim
  LABELS accuracy
  TIMEOUT 1200)
hilt_test(precision_plan_sim_tests
  SOURCES precision_plan_sim_test.cpp
  LIBS hilt::estimation hilt::sim
  LABELS accuracy
  TIMEOUT 1200)
