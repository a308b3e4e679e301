# textile::proto: messages shared by store, indexer and services; the services' gRPC stubs are
# generated here as well when their .proto files land.
add_library(textile_proto textile.proto)
add_library(textile::proto ALIAS textile_proto)
target_link_libraries(textile_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(textile_proto PUBLIC ${PROJECT_BINARY_DIR})
protobuf_generate(TARGET textile_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)

# gRPC services (package textile.v1): messages and stubs of one service per library.
function(textile_add_grpc_proto NAME PROTO)
  add_library(textile_${NAME}_proto ${PROTO})
  add_library(textile::${NAME}_proto ALIAS textile_${NAME}_proto)
  target_link_libraries(textile_${NAME}_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
  target_include_directories(textile_${NAME}_proto PUBLIC ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/proto)
  protobuf_generate(TARGET textile_${NAME}_proto LANGUAGE cpp
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
  protobuf_generate(TARGET textile_${NAME}_proto LANGUAGE grpc
    GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
    PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
    IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
endfunction()
textile_add_grpc_proto(render textile/v1/render.proto)
