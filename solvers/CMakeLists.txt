# solvers: PIBT (with swap) and LaCAM* (anytime, complete), plus step-wise
# policies built on them. C++20 standard library and mapfw_core only.
file(GLOB MAPFW_SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_solvers STATIC ${MAPFW_SOLVERS_SOURCES})
target_include_directories(mapfw_solvers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_solvers PUBLIC mapfw_core Threads::Threads)
