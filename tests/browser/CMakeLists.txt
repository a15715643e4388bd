# The operator's panel in a real browser (docs/panel.md): Selenium drives headless Chromium against
# `hilt serve`. Label `browser`; skipped (exit 77) when chromium, chromedriver or python3-selenium
# is absent. Debian's python3-selenium is for the system python3, so that one is used. One at a
# time (RESOURCE_LOCK): each starts its own Chromium.
find_program(HILT_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT HILT_SYSTEM_PYTHON)
  find_program(HILT_SYSTEM_PYTHON python3)
endif()
foreach(case pass_flow abort_stops_the_table failing_unit viewers_and_security prompt_and_reopen
             restart_after_crash_shows_interrupted marginal_pass
             batch_of_three batch_abort_over_real_links)
  add_test(NAME browser_${case}
           COMMAND ${HILT_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/panel_browser_test.py
                   PanelBrowserTest.test_${case})
  set_tests_properties(browser_${case} PROPERTIES
    LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 240 RESOURCE_LOCK chromium
    ENVIRONMENT "HILT_EXE=$<TARGET_FILE:hilt>")
endforeach()
