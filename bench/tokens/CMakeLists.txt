mapfw_add_bench(NAME tokens_bench SOURCES tokens_bench.cpp LIBS mapfw_tokens)
