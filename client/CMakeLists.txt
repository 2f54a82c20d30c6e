# client: the user-side API of the service (submit, status, results, cancel,
# watch), result tables, and the embedded mode (coordinator + N local workers).
find_package(nlohmann_json 3 REQUIRED)
file(GLOB MAPFW_CLIENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_client STATIC ${MAPFW_CLIENT_SOURCES})
target_include_directories(mapfw_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_client PUBLIC mapfw_server mapfw_proto mapfw_proto_results mapfw_eval mapfw_report PRIVATE nlohmann_json::nlohmann_json)
