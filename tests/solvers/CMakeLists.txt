mapfw_add_test(NAME solvers_tests LABELS unit
  SOURCES pibt_test.cpp lacam_test.cpp policies_test.cpp pibt_preferences_test.cpp sipp_test.cpp lns_test.cpp
          priorities_test.cpp
  LIBS mapfw_solvers)
# sipp_test.cpp tests the LNS refiner's planner, a private header of the layer.
target_include_directories(solvers_tests PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
