# textile::proto: messages shared by store, indexer and services; the services' gRPC stubs are
# generated here as well when their .proto files land.
add_library(textile_proto textile.proto)
add_library(textile::proto ALIAS textile_proto)
target_link_libraries(textile_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(textile_proto PUBLIC ${PROJECT_BINARY_DIR})
protobuf_generate(TARGET textile_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
