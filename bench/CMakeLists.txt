# Google Benchmark programs, one folder per layer (bench/<layer>/CMakeLists.txt).
# Every figure is printed next to a baseline measured in the same run.
find_package(benchmark REQUIRED)

# mapfw_add_bench(NAME name SOURCES a.cpp ... LIBS lib ...)
function(mapfw_add_bench)
  cmake_parse_arguments(B "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${B_NAME} ${B_SOURCES})
  target_link_libraries(${B_NAME} PRIVATE benchmark::benchmark ${B_LIBS})
  target_include_directories(${B_NAME} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/bench)
  target_compile_definitions(${B_NAME} PRIVATE MAPFW_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
endfunction()

file(GLOB bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS bench_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
