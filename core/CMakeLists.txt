# core: grid, map I/O and generators, instances, distance tables, simulator,
# metrics, validator. C++20 standard library only.
file(GLOB MAPFW_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_core STATIC ${MAPFW_CORE_SOURCES})
target_include_directories(mapfw_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_core PUBLIC Threads::Threads)
