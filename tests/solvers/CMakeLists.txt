mapfw_add_test(NAME solvers_tests LABELS unit
  SOURCES test_pibt.cpp test_lacam.cpp test_policies.cpp test_pibt_preferences.cpp
  LIBS mapfw_solvers)
