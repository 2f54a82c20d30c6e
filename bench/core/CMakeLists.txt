mapfw_add_bench(NAME core_bench SOURCES core_bench.cpp LIBS mapfw_core)
