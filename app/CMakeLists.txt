# The `mapfw` binary. Each subcommand lives in commands/<name>.cpp and registers
# itself (see command_registry.hpp), so adding a command touches no shared file.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# The helpers the commands share (comma lists, whole numbers, map loading, child processes, the
# exit codes of main), a library of their own because the harnesses in bench/ that run mapfw
# binaries use them too.
add_library(mapfw_cli STATIC cli_main.cpp cli_util.cpp child_process.cpp)
target_include_directories(mapfw_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mapfw_cli PUBLIC CLI11::CLI11 mapfw_core)
file(GLOB MAPFW_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(mapfw main.cpp command_registry.cpp ${MAPFW_COMMAND_SOURCES})
# The commands reach every layer. All of them exist wherever app is built (the lean build, which
# lacks the service layers, builds no app); only the trainer is optional, below.
target_link_libraries(mapfw PRIVATE mapfw_cli nlohmann_json::nlohmann_json mapfw_core mapfw_solvers mapfw_tokens
                      mapfw_expert_data mapfw_arrow mapfw_model mapfw_interop mapfw_osm mapfw_eval mapfw_report
                      mapfw_storage mapfw_server mapfw_worker mapfw_client mapfw_embedded)
# The trainer stays a separate executable (see commands/train.cpp): `mapfw train` runs it.
if(TARGET mapfw-train)
  target_compile_definitions(mapfw PRIVATE MAPFW_TRAIN_BINARY="$<TARGET_FILE:mapfw-train>")
  add_dependencies(mapfw mapfw-train)
endif()
