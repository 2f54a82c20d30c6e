# Tests of commands that live only in the app layer (`mapfw bench solve`, `mapfw gen-maps`, `mapfw instance`, `mapfw solve --stats`), run as a user would.
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME app_cli_tests LABELS e2e SOURCES bench_solve_test.cpp gen_maps_test.cpp instance_test.cpp solve_test.cpp
    cli_bounds_test.cpp flag_language_test.cpp
    LIBS nlohmann_json::nlohmann_json mapfw_core)
  add_dependencies(app_cli_tests mapfw)
endif()
# The commands' shared helpers (comma lists, whole numbers): app's mapfw_cli.
if(TARGET mapfw)
  mapfw_add_test(NAME app_cli_util_test LABELS unit SOURCES cli_util_test.cpp ../allocation_cap.cpp LIBS mapfw_cli)
endif()
