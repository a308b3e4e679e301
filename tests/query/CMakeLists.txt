# Query service tests (`ctest -L query`): exactness against brute force, the loader and its
# catch-up, the gRPC server started for real on port 0, MPI shards with real mpirun.
# Test clients of the standard health and reflection protocols (their .protos are not in Debian).
add_library(query_test_protos protos/health.proto protos/reflection.proto)
target_link_libraries(query_test_protos PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(query_test_protos PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET query_test_protos LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET query_test_protos LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

foreach(name searcher catalogue_loader server mpi client)
  textile_add_test(NAME query_${name}_test SRCS ${name}_test.cc
    DEPS textile::query textile::testing_query query_test_protos)
endforeach()
target_compile_definitions(query_mpi_test PRIVATE ${TEXTILE_MPIEXEC_DEF})
add_dependencies(query_server_test textile-query-server)
add_dependencies(query_mpi_test textile-query-server)
add_dependencies(query_client_test textile-query-server textile-query textile-query-load
  textile-index)
if(TARGET textile_query_python)
  add_dependencies(query_client_test textile_query_python)
endif()
