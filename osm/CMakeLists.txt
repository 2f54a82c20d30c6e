# mapfw_osm: the real-world map generator (SPEC §9). libosmium is header-only;
# it needs zlib, bzip2 and expat for reading .osm/.osm.bz2/.osm.pbf, and threads
# for its pbf decoder. libpng writes previews. The SHA-256 that names the
# input file in provenance.json is core's (mapfw/core/sha256.hpp).
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(EXPAT REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_path(OSMIUM_INCLUDE_DIR osmium/version.hpp REQUIRED)
find_path(PROTOZERO_INCLUDE_DIR protozero/version.hpp REQUIRED)

file(GLOB MAPFW_OSM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_osm ${MAPFW_OSM_SOURCES})
target_include_directories(mapfw_osm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(mapfw_osm SYSTEM PRIVATE ${OSMIUM_INCLUDE_DIR} ${PROTOZERO_INCLUDE_DIR})
target_link_libraries(mapfw_osm
  PUBLIC mapfw_core
  PRIVATE ZLIB::ZLIB BZip2::BZip2 EXPAT::EXPAT PNG::PNG nlohmann_json::nlohmann_json Threads::Threads)
