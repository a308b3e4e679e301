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
textile_add_grpc_proto(query textile/v1/query.proto)
# The health service's client (textile-web's /healthz, the tests' health checks).
textile_add_grpc_proto(grpc_health grpc_health.proto)
# Messages between an MPI query server's ranks (query_shard.proto: internal, no service).
add_library(textile_query_shard_proto query_shard.proto)
add_library(textile::query_shard_proto ALIAS textile_query_shard_proto)
target_link_libraries(textile_query_shard_proto PUBLIC textile::proto textile::query_proto)
protobuf_generate(TARGET textile_query_shard_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/proto)
# Python stubs of the query service for the example client (build/python/).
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
