mapfw_add_test(NAME solvers_tests LABELS unit
  SOURCES test_pibt.cpp test_lacam.cpp test_policies.cpp test_pibt_preferences.cpp test_sipp.cpp test_lns.cpp
          test_priorities.cpp
  LIBS mapfw_solvers)
# test_sipp.cpp tests the LNS refiner's planner, a private header of the layer.
target_include_directories(solvers_tests PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
