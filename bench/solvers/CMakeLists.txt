mapfw_add_bench(NAME solvers_bench SOURCES solvers_bench.cpp LIBS mapfw_solvers)
