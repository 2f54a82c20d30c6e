# eval: the solver registry (names -> step-wise policies), episode runs over
# maps x agent counts x seeds, and their aggregation into tables. Shared by the
# `mapfw eval` command and the service's workers.
file(GLOB MAPFW_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_eval STATIC ${MAPFW_EVAL_SOURCES})
target_include_directories(mapfw_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Suite files (suite*.cpp) are YAML, read with yaml-cpp.
find_package(yaml-cpp REQUIRED)
# The results JSON lines (episode_results.cpp) are read, and their strings escaped, with nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
# A model is named by the SHA-256 of its weight file (model_identity): core's
# (mapfw/core/sha256.hpp). mapfw_osm reads the europe suites' OSM extracts (suite_osm.cpp).
target_link_libraries(mapfw_eval PUBLIC mapfw_core mapfw_solvers mapfw_model PRIVATE mapfw_osm yaml-cpp nlohmann_json::nlohmann_json)
