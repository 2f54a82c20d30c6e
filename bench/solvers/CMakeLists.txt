mapfw_add_bench(NAME solvers_bench SOURCES solvers_bench.cpp LIBS mapfw_solvers)
mapfw_add_bench(NAME tables_bench SOURCES tables_bench.cpp LIBS mapfw_core)
