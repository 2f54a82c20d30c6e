# GoogleTest suites, one folder per layer. Labels: `unit` (fast, default),
# `e2e` (whole pipelines, real processes), `fault` (kills, corrupt files).
find_package(GTest REQUIRED)
# Public test data (maps, configs, OSM extracts) lives beside the checkout, never inside it.
set(MAPFW_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "the shared/ folder with public test data")
include(GoogleTest)

# mapfw_add_test(NAME name LABELS l1 [l2] SOURCES a.cpp ... LIBS lib ...)
function(mapfw_add_test)
  cmake_parse_arguments(T "" "NAME" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE GTest::gtest_main ${T_LIBS})
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${T_NAME} PRIVATE
    MAPFW_SHARED_DIR="${MAPFW_SHARED_DIR}"
    MAPFW_BINARY_DIR="${PROJECT_BINARY_DIR}"
    MAPFW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

# MAPFW_TEST_LAYERS: the test folders to build, all when empty. The sanitizer stage of
# scripts/setup.sh builds only the folders whose tests read outside input (parsers, readers,
# the service), so it does not compile the whole suite a second time.
set(MAPFW_TEST_LAYERS "" CACHE STRING "test folders to build (empty: all), e.g. core;tokens;service")
file(GLOB test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS test_dirs)
  get_filename_component(layer ${dir} NAME)
  if(MAPFW_TEST_LAYERS AND NOT layer IN_LIST MAPFW_TEST_LAYERS)
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
