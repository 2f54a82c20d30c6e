if(TARGET mapfw_client)
  mapfw_add_bench(NAME service_bench SOURCES service_bench.cpp LIBS mapfw_client mapfw_embedded mapfw_server mapfw_worker)
  target_compile_definitions(service_bench PRIVATE MAPFW_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()
