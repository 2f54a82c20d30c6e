# worker: leases shards from the coordinator, runs eval shards through the eval
# layer's solvers and datagen shards through the tokens layer's dataset writer,
# streams the results back.
file(GLOB MAPFW_WORKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_worker STATIC ${MAPFW_WORKER_SOURCES})
target_include_directories(mapfw_worker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_worker PUBLIC mapfw_proto mapfw_proto_results mapfw_eval mapfw_expert_data)
