mapfw_add_bench(NAME tokens_bench SOURCES tokens_bench.cpp LIBS mapfw_tokens)
mapfw_add_bench(NAME expert_data_bench SOURCES expert_data_bench.cpp LIBS mapfw_expert_data)
