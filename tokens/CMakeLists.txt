# tokens: MAPF-GPT observation tokens (vocabulary, encoder, decoder), SRE inputs,
# world-model targets and the dataset shard format. C++20 std + mapfw_core only.
file(GLOB MAPFW_TOKENS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_tokens STATIC ${MAPFW_TOKENS_SOURCES})
target_include_directories(mapfw_tokens PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_tokens PUBLIC mapfw_core Threads::Threads)

# mapfw_dataset: the expert pipeline (LaCAM* plans -> rows -> shards or a row
# stream). Kept apart so that the tokenizer itself carries no solver code.
file(GLOB MAPFW_DATASET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dataset/*.cpp)
add_library(mapfw_dataset STATIC ${MAPFW_DATASET_SOURCES})
target_link_libraries(mapfw_dataset PUBLIC mapfw_tokens mapfw_solvers)
