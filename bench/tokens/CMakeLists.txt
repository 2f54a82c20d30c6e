mapfw_add_bench(NAME tokens_bench SOURCES tokens_bench.cpp LIBS mapfw_tokens)
mapfw_add_bench(NAME dataset_bench SOURCES dataset_bench.cpp LIBS mapfw_expert_data)
