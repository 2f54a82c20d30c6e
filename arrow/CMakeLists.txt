# arrow: Arrow IPC files (writer and reader, from the Arrow columnar specification)
# and the field's Arrow datasets (MAPF-World release, MAPF-GPT) to and from our
# shards. C++20 std + mapfw_tokens only, FlatBuffers metadata written by hand:
# the trainer links it, and the trainer builds on bare accelerator machines
# (docs/interop.md, "Arrow datasets").
file(GLOB MAPFW_ARROW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_arrow STATIC ${MAPFW_ARROW_SOURCES})
target_include_directories(mapfw_arrow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_arrow PUBLIC mapfw_tokens)
