# hilt::panel: the operator's web panel behind `hilt serve` (Boost.Beast HTTP + WebSocket). The
# page's files in assets/ are compiled in as string literals: no CDN, no JavaScript build.
set(HILT_PANEL_ASSETS
  "index.html|text/html"
  "panel.css|text/css"
  "panel.js|text/javascript"
)
set(HILT_PANEL_ASSET_ENTRIES "")
foreach(entry IN LISTS HILT_PANEL_ASSETS)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 type)
  set(file ${CMAKE_CURRENT_SOURCE_DIR}/assets/${name})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${file})
  file(READ ${file} text)
  string(APPEND HILT_PANEL_ASSET_ENTRIES
         "      {\"/${name}\", \"${type}; charset=utf-8\", R\"hilt_asset(${text})hilt_asset\"},\n")
endforeach()
configure_file(assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp @ONLY)

hilt_library(panel SOURCES
  access.cpp
  control.cpp
  fleet_view.cpp
  live_run.cpp
  run_view.cpp
  station_panel.cpp
  api.cpp
  panel_server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp
)
target_link_libraries(hilt_panel
  PUBLIC hilt::run hilt::db hilt::report hilt::station nlohmann_json::nlohmann_json
  PRIVATE Boost::boost Threads::Threads)
