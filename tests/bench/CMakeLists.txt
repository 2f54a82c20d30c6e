# The harnesses of bench/ that are programs of their own (not Google Benchmark programs), run as a
# user would: mapfw-bench-training (bench/training), built with MAPFW_BUILD_BENCH.
if(TARGET mapfw AND MAPFW_BUILD_BENCH AND NOT MAPFW_LEAN)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME bench_training_test LABELS e2e SOURCES bench_training_test.cpp LIBS nlohmann_json::nlohmann_json mapfw_core)
  add_dependencies(bench_training_test mapfw mapfw-bench-training)
endif()
