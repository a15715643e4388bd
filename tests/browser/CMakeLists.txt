# The operator's panel in a real browser (docs/panel.md): Selenium drives headless Chromium against
# `hilt serve`. Label `browser`; skipped (exit 77) when chromium, chromedriver or python3-selenium
# is absent. Debian's python3-selenium is for the system python3, so that one is used. Every case
# in one process (one ctest test), so that they share one Chromium (starting one costs seconds);
# one case alone: `python3 tests/browser/panel_browser_test.py PanelBrowserTest.test_pass_flow`
# with HILT_EXE set. RESOURCE_LOCK: the report's screenshot tests start Chromium too.
find_program(HILT_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HILT_SYSTEM_PYTHON)
  find_program(HILT_SYSTEM_PYTHON python3)
endif()
add_test(NAME browser_panel
         COMMAND ${HILT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/panel_browser_test.py -v)
# COST: its wall time in seconds, so that a fresh build tree starts it first under ctest -j2
# (tests/integration/slow_first.cmake).
set_tests_properties(browser_panel PROPERTIES
  LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600 RESOURCE_LOCK chromium COST 60
  ENVIRONMENT "HILT_EXE=$<TARGET_FILE:hilt>")
