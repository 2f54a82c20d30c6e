mapfw_add_bench(NAME core_bench SOURCES core_bench.cpp LIBS mapfw_core)
mapfw_add_bench(NAME instance_bench SOURCES instance_bench.cpp LIBS mapfw_core)
