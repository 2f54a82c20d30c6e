# proto: the service protocol (mapfw/v1/service.proto) and the standard health
# protocol (grpc/health/v1/health.proto). All generated code lives in
# this one library so protoc output is compiled once; it also holds the protocol's
# plain helpers (job spec validation and episode enumeration, tokens, channels).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(MAPFW_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
set(gen_files)
# mapfw_protoc(mapfw/v1/service): message and service code of one .proto under this folder.
function(mapfw_protoc name)
  set(out ${gen_dir}/${name}.pb.cc ${gen_dir}/${name}.pb.h ${gen_dir}/${name}.grpc.pb.cc ${gen_dir}/${name}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${gen_dir}
      --grpc_out=${gen_dir}
      --plugin=protoc-gen-grpc=${MAPFW_GRPC_CPP_PLUGIN}
      ${CMAKE_CURRENT_SOURCE_DIR}/${name}.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.proto
    COMMENT "protoc: ${name}.proto")
  set(gen_files ${gen_files} ${out} PARENT_SCOPE)
endfunction()
mapfw_protoc(mapfw/v1/service)
# The standard health-checking protocol, for our own probes of the coordinator.
mapfw_protoc(grpc/health/v1/health)

file(GLOB MAPFW_PROTO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_proto STATIC ${gen_files} ${MAPFW_PROTO_SOURCES})
target_include_directories(mapfw_proto PUBLIC ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Generated code is not ours to warn about.
set_source_files_properties(${gen_files} PROPERTIES COMPILE_OPTIONS "-w")
target_link_libraries(mapfw_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf mapfw_core)

# The conversion between result rows and the eval layer's episode records
# (mapfw/proto/episode_row.hpp): its own library, so the coordinator and the store,
# which only pass rows through, do not link the eval layer. Workers and clients do.
add_library(mapfw_proto_results STATIC ${CMAKE_CURRENT_SOURCE_DIR}/results/episode_row.cpp)
target_link_libraries(mapfw_proto_results PUBLIC mapfw_proto mapfw_eval)
