# storage: the coordinator's durable state in one SQLite file (WAL), schema
# migrations, and shard files written beside it.
find_package(SQLite3 REQUIRED)
file(GLOB MAPFW_STORAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_storage STATIC ${MAPFW_STORAGE_SOURCES})
target_include_directories(mapfw_storage PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_storage PUBLIC mapfw_proto SQLite::SQLite3)
