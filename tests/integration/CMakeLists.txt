# End-to-end tests of hilt run: in-process simulated rig, and `hilt sim` behind real links.
if(TARGET hilt_run)
  hilt_test(integration_sim_run_test SOURCES sim_run_test.cpp LIBS hilt::run)
endif()
