# mapfw-bench-training: short-budget LaCAM* quality on the training distribution, one mapfw
# build against another (docs/solvers.md). Not a Google Benchmark program: it runs `mapfw solve`
# children, so it needs the app (its default binary is this build's mapfw).
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(mapfw-bench-training mapfw_bench_training.cpp)
  target_link_libraries(mapfw-bench-training PRIVATE mapfw_cli nlohmann_json::nlohmann_json mapfw_core)
  target_compile_definitions(mapfw-bench-training PRIVATE MAPFW_BINARY="$<TARGET_FILE:mapfw>")
  add_dependencies(mapfw-bench-training mapfw)
endif()
