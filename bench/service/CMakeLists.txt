if(TARGET mapfw_client)
  mapfw_add_bench(NAME service_bench SOURCES service_bench.cpp LIBS mapfw_client mapfw_embedded mapfw_server mapfw_worker)
  target_compile_definitions(service_bench PRIVATE MAPFW_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()
if(TARGET mapfw_client)
  # The coordinator under one token holder: a plain program printing each figure beside its baseline.
  add_executable(token_holder_bench token_holder_bench.cpp)
  target_link_libraries(token_holder_bench PRIVATE mapfw_client mapfw_server)
endif()
