# eval: the solver registry (names -> step-wise policies), episode runs over
# maps x agent counts x seeds, and their aggregation into tables. Shared by the
# `mapfw eval` command and the service's workers.
file(GLOB MAPFW_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_eval STATIC ${MAPFW_EVAL_SOURCES})
target_include_directories(mapfw_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Suite files (suite*.cpp) are YAML, read with yaml-cpp.
find_package(yaml-cpp REQUIRED)
target_link_libraries(mapfw_eval PUBLIC mapfw_core PRIVATE yaml-cpp)
# A model is named by the SHA-256 of its weight file (model_identity): the hash is
# osm's (mapfw/osm/sha256.hpp, OpenSSL), the lowest layer that has one.
if(NOT TARGET mapfw_osm)
  message(FATAL_ERROR "eval: MAPF-World models are named by the SHA-256 of their weight file, which needs mapfw_osm")
endif()
foreach(lib mapfw_solvers mapfw_model mapfw_osm)
  if(TARGET ${lib})
    target_link_libraries(mapfw_eval PUBLIC ${lib})
    string(TOUPPER ${lib} upper)
    target_compile_definitions(mapfw_eval PRIVATE ${upper}_AVAILABLE=1)
  endif()
endforeach()
