mapfw_add_test(NAME core_tests LABELS unit
  SOURCES simulator_test.cpp simulator_property_test.cpp instance_test.cpp map_io_test.cpp
          distance_test.cpp plan_test.cpp generators_test.cpp movingai_warehouse_test.cpp
          numpy_random_test.cpp policy_time_test.cpp input_limits_test.cpp sha256_test.cpp json_string_test.cpp comma_list_test.cpp
          csv_field_test.cpp byte_io_test.cpp batch_step_test.cpp line_reader_test.cpp
          episode_grid_test.cpp ../allocation_cap.cpp
  LIBS mapfw_core)
mapfw_add_test(NAME core_atomic_file_tests LABELS unit fault SOURCES atomic_file_test.cpp LIBS mapfw_core)
# The binary is not part of the lean (std + Eigen) build.
if(TARGET mapfw)
  mapfw_add_test(NAME cli_core_tests LABELS e2e SOURCES cli_test.cpp LIBS mapfw_core)
  add_dependencies(cli_core_tests mapfw)
endif()
