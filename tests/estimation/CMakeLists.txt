hilt_test(estimation_tests
  SOURCES gravity_test.cpp segmentation_test.cpp gyro_encoder_test.cpp gyro_accel_test.cpp
          analysis_test.cpp
  LIBS hilt::estimation)
