# The panel without a browser: access checks, the run engine's events interface, the API over the
# station (real database, real in-process simulated runs), and the HTTP/WebSocket server over real
# loopback sockets.
hilt_test(panel_access_test SOURCES access_test.cpp LIBS hilt::panel LABELS unit)
hilt_test(run_events_test SOURCES run_events_test.cpp LIBS hilt::run LABELS unit)
hilt_test(panel_api_test SOURCES api_test.cpp LIBS hilt::panel hilt::report LABELS integration)
hilt_test(panel_server_test SOURCES server_test.cpp LIBS hilt::panel Boost::boost LABELS unit)
