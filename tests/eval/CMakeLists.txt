find_package(nlohmann_json 3 REQUIRED)
mapfw_add_test(NAME suite_tests LABELS unit SOURCES suite_maps_test.cpp suite_file_test.cpp suite_pogema_test.cpp
  text_table_test.cpp pogema_instance_test.cpp suite_limits_test.cpp episode_results_test.cpp solver_registry_test.cpp
  ../allocation_cap.cpp
  LIBS mapfw_eval nlohmann_json::nlohmann_json)
# The episode runner and its aggregation (run_tasks, aggregate).
mapfw_add_test(NAME eval_tests LABELS unit SOURCES runner_test.cpp LIBS mapfw_eval)
if(TARGET mapfw)
  mapfw_add_test(NAME eval_cli_tests LABELS e2e SOURCES eval_cli_test.cpp eval_out_test.cpp LIBS nlohmann_json::nlohmann_json)
  add_dependencies(eval_cli_tests mapfw)
endif()
if(TARGET mapfw)
  mapfw_add_test(NAME committed_model_test LABELS e2e SOURCES committed_model_test.cpp LIBS nlohmann_json::nlohmann_json)
  add_dependencies(committed_model_test mapfw)
endif()
