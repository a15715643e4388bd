# hilt::core: what every library shares: errors, Diagnostics, Clock, angle wrapping, the site, stop
# signals, sha256, UTC time text.
configure_file(version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.hpp @ONLY)
hilt_library(core SOURCES diagnostics.cpp sha256.cpp stop_signals.cpp utc_time.cpp verdict.cpp)
target_link_libraries(hilt_core PRIVATE OpenSSL::Crypto)
target_include_directories(hilt_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
