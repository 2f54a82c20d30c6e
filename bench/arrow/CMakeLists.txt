mapfw_add_bench(NAME arrow_export_bench SOURCES export_bench.cpp LIBS mapfw_arrow)
