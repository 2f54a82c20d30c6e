mapfw_add_test(NAME report_tests LABELS unit SOURCES results_test.cpp paired_test.cpp plot_test.cpp episode_render_test.cpp world_prediction_test.cpp
  LIBS mapfw_report)

# The report and the episode animation rendered by a real browser (Debian
# `chromium`, installed by scripts/setup.sh).
find_program(MAPFW_CHROMIUM NAMES chromium chromium-browser google-chrome)
find_package(PNG)
if(MAPFW_CHROMIUM AND PNG_FOUND AND TARGET mapfw)
  mapfw_add_test(NAME report_browser_tests LABELS e2e SOURCES browser_test.cpp LIBS mapfw_report PNG::PNG)
  target_compile_definitions(report_browser_tests PRIVATE MAPFW_CHROMIUM="${MAPFW_CHROMIUM}")
  add_dependencies(report_browser_tests mapfw)
else()
  message(WARNING "report_browser_tests left out: needs chromium (found: ${MAPFW_CHROMIUM}) and libpng")
endif()

# `mapfw render` with the committed tiny checkpoint (models/tiny).
if(TARGET mapfw AND TARGET mapfw_model)
  mapfw_add_test(NAME render_cli_tests LABELS e2e SOURCES render_cli_test.cpp)
  add_dependencies(render_cli_tests mapfw)
endif()

# `mapfw report --compare` run as a user would, on a real `mapfw eval --out` file.
mapfw_add_test(NAME report_cli_tests LABELS e2e SOURCES report_cli_test.cpp)
add_dependencies(report_cli_tests mapfw)
