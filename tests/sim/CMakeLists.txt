hilt_test(sim_tests
  SOURCES axis_profile_test.cpp turntable_model_test.cpp
  LIBS hilt::sim)
