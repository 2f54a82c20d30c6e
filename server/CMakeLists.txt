# server: the coordinator (gRPC Jobs + Work services over the SQLite store) and
# its Prometheus endpoint.
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(absl CONFIG REQUIRED)
file(GLOB MAPFW_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_server STATIC ${MAPFW_SERVER_SOURCES})
target_include_directories(mapfw_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_server PUBLIC mapfw_storage mapfw_proto PRIVATE prometheus-cpp::pull absl::synchronization)
