mapfw_add_bench(NAME bench_solvers SOURCES solvers_bench.cpp LIBS mapfw_solvers)
