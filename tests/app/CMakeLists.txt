# Tests of commands that live only in the app layer (`mapfw bench training`, `mapfw bench solve`, `mapfw gen-maps`), run as a user would.
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME app_cli_tests LABELS e2e SOURCES bench_training_test.cpp bench_solve_test.cpp gen_maps_test.cpp instance_test.cpp
    LIBS nlohmann_json::nlohmann_json mapfw_core)
  add_dependencies(app_cli_tests mapfw)
endif()
# The commands' shared helpers (comma lists, whole numbers), compiled from app/ directly: the
# binary is the only target app builds.
if(TARGET mapfw)
  find_package(CLI11 CONFIG REQUIRED)
  mapfw_add_test(NAME app_cli_util_test LABELS unit SOURCES cli_util_test.cpp ${PROJECT_SOURCE_DIR}/app/cli_util.cpp
    LIBS mapfw_core CLI11::CLI11)
  target_include_directories(app_cli_util_test PRIVATE ${PROJECT_SOURCE_DIR}/app)
endif()
