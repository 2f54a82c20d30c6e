# embedded: the coordinator's parts run in this process, for the commands that need no
# running coordinator: the embedded mode (`mapfw eval --workers N`: a coordinator on
# loopback, N `mapfw work` processes, one SQLite file) and a results database read
# straight from its file (`mapfw report --db`). The client library stays a thin client
# of the protocol; this library is where the server, the store and the solver registry
# (which names the coordinator accepts) come in.
file(GLOB MAPFW_EMBEDDED_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_embedded STATIC ${MAPFW_EMBEDDED_SOURCES})
target_include_directories(mapfw_embedded PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_embedded PUBLIC mapfw_client mapfw_proto_results mapfw_eval PRIVATE mapfw_server mapfw_storage)
