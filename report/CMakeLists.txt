# report: results files -> summaries -> self-contained HTML/SVG/CSV reports, and
# animated SVG/HTML renderings of single episodes (`mapfw report`, `mapfw render`).
find_package(nlohmann_json 3 REQUIRED)
file(GLOB MAPFW_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_report STATIC ${MAPFW_REPORT_SOURCES})
target_include_directories(mapfw_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_report PUBLIC mapfw_eval mapfw_model PRIVATE nlohmann_json::nlohmann_json)
