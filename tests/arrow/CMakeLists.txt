mapfw_add_test(NAME test_arrow LABELS unit SOURCES arrow_test.cpp LIBS mapfw_arrow)
# A real Arrow reader (apache-arrow under node) on the CLI's exports.
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME test_arrow_node LABELS e2e SOURCES node_reader_test.cpp LIBS mapfw_arrow nlohmann_json::nlohmann_json)
  add_dependencies(test_arrow_node mapfw)
endif()
mapfw_add_test(NAME test_arrow_hostile LABELS unit SOURCES hostile_test.cpp LIBS mapfw_arrow)
