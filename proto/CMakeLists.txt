# proto: the service protocol (mapfw/v1/service.proto). All generated code lives in
# this one library so protoc output is compiled once; it also holds the protocol's
# plain helpers (job spec validation and episode enumeration, tokens, channels).
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(MAPFW_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(proto_src ${CMAKE_CURRENT_SOURCE_DIR}/mapfw/v1/service.proto)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_files
  ${gen_dir}/mapfw/v1/service.pb.cc ${gen_dir}/mapfw/v1/service.pb.h
  ${gen_dir}/mapfw/v1/service.grpc.pb.cc ${gen_dir}/mapfw/v1/service.grpc.pb.h)
file(MAKE_DIRECTORY ${gen_dir})
add_custom_command(
  OUTPUT ${gen_files}
  COMMAND protobuf::protoc
    --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
    --cpp_out=${gen_dir}
    --grpc_out=${gen_dir}
    --plugin=protoc-gen-grpc=${MAPFW_GRPC_CPP_PLUGIN}
    ${proto_src}
  DEPENDS ${proto_src}
  COMMENT "protoc: mapfw/v1/service.proto")

file(GLOB MAPFW_PROTO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_proto STATIC ${gen_files} ${MAPFW_PROTO_SOURCES})
target_include_directories(mapfw_proto PUBLIC ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Generated code is not ours to warn about.
set_source_files_properties(${gen_files} PROPERTIES COMPILE_OPTIONS "-w")
target_link_libraries(mapfw_proto PUBLIC gRPC::grpc++ protobuf::libprotobuf mapfw_core)
