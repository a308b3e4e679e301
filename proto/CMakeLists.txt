# textile::proto: messages shared by store, indexer and services; the services' gRPC stubs are
# generated here as well when their .proto files land.
add_library(textile_proto textile.proto)
add_library(textile::proto ALIAS textile_proto)
target_link_libraries(textile_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(textile_proto PUBLIC ${PROJECT_BINARY_DIR})
protobuf_generate(TARGET textile_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)

# textile::query_proto: the public query service (textile/v1/query.proto, package textile.v1)
# with its gRPC C++ stubs, and the messages between an MPI server's ranks (query_shard.proto);
# Python stubs for the example client land in build/python/.
add_library(textile_query_proto textile/v1/query.proto query_shard.proto)
add_library(textile::query_proto ALIAS textile_query_proto)
target_link_libraries(textile_query_proto PUBLIC textile::proto protobuf::libprotobuf gRPC::grpc++)
# The generated files include each other as "textile/v1/...".
target_include_directories(textile_query_proto PUBLIC ${PROJECT_BINARY_DIR} ${PROJECT_BINARY_DIR}/proto)
protobuf_generate(TARGET textile_query_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
# gRPC stubs for the service file only (query_shard.proto has no service).
protobuf_generate(TARGET textile_query_proto LANGUAGE grpc PROTOS textile/v1/query.proto
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)

find_program(TEXTILE_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(TEXTILE_GRPC_PYTHON_PLUGIN)
  set(python_out ${PROJECT_BINARY_DIR}/python)
  add_custom_command(
    OUTPUT ${python_out}/textile/v1/query_pb2.py ${python_out}/textile/v1/query_pb2_grpc.py
    COMMAND ${CMAKE_COMMAND} -E make_directory ${python_out}
    COMMAND protobuf::protoc -I ${CMAKE_CURRENT_SOURCE_DIR} --python_out=${python_out}
            --grpc_out=${python_out} --plugin=protoc-gen-grpc=${TEXTILE_GRPC_PYTHON_PLUGIN}
            textile/v1/query.proto
    DEPENDS textile/v1/query.proto
    COMMENT "Python stubs of textile/v1/query.proto")
  add_custom_target(textile_query_python ALL
    DEPENDS ${python_out}/textile/v1/query_pb2.py ${python_out}/textile/v1/query_pb2_grpc.py)
endif()
