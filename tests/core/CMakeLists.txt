mapfw_add_test(NAME core_tests LABELS unit
  SOURCES simulator_test.cpp simulator_property_test.cpp instance_test.cpp map_io_test.cpp
          distance_test.cpp plan_test.cpp generators_test.cpp
  LIBS mapfw_core)
mapfw_add_test(NAME eval_tests LABELS unit SOURCES eval_test.cpp LIBS mapfw_eval)
mapfw_add_test(NAME cli_core_tests LABELS e2e SOURCES cli_test.cpp LIBS mapfw_core)
add_dependencies(cli_core_tests mapfw)
