# Google Benchmark programs. Several layers add here: one mapfw_add_bench line per target.
find_package(benchmark REQUIRED)
# mapfw_add_bench(target source.cpp lib...)
function(mapfw_add_bench name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARGN})
  target_compile_definitions(${name} PRIVATE MAPFW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endfunction()

mapfw_add_bench(bench_solvers solvers_bench.cpp mapfw_solvers)
