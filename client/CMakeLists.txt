# client: the user-side API of the service (submit, status, results, cancel,
# watch), job specs of `mapfw eval` runs, and raw result rows: a thin client of the
# protocol. It links no server, store or solver registry (the embedded mode, which
# needs them, is the embedded library), and neither eval, report nor model: rows
# become episode records and summaries where they are read (mapfw_proto_results,
# mapfw_report), and which solvers get a model is the protocol's rule.
find_package(nlohmann_json 3 REQUIRED)
file(GLOB MAPFW_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_client STATIC ${MAPFW_CLIENT_SOURCES})
target_include_directories(mapfw_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_client PUBLIC mapfw_proto PRIVATE nlohmann_json::nlohmann_json)
