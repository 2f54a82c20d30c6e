# tokens: MAPF-GPT observation tokens (vocabulary, encoder, decoder), SRE inputs,
# world-model targets and the dataset shard format. C++20 std + mapfw_core only.
file(GLOB MAPFW_TOKENS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_tokens STATIC ${MAPFW_TOKENS_SOURCES})
target_include_directories(mapfw_tokens PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_tokens PUBLIC mapfw_core Threads::Threads)

# mapfw_expert_data: the expert pipeline (LaCAM* plans -> rows -> shards or a row
# stream). Kept apart so that the tokenizer itself carries no solver code.
file(GLOB MAPFW_EXPERT_DATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/expert_data/*.cpp)
add_library(mapfw_expert_data STATIC ${MAPFW_EXPERT_DATA_SOURCES})
target_link_libraries(mapfw_expert_data PUBLIC mapfw_tokens mapfw_solvers)
