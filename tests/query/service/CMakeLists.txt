# The loader and its catch-up, the gRPC server started for real on port 0, MPI shards with real
# mpirun, the client, the servers' security, hostile callers, memory over many catch-ups, the
# catalogue's own ranking and zoomed uploads.
foreach(name catalogue_loader server mpi client server_security hostile_callers memory
             catalogue_ranking zoom)
  textile_add_test(NAME service_${name}_test SRCS ${name}_test.cc
    DEPS textile::query_service textile::testing_query textile::testing_grpc)
endforeach()
target_compile_definitions(service_mpi_test PRIVATE ${TEXTILE_MPIEXEC_DEF})
add_dependencies(service_server_test textile-query-server)
add_dependencies(service_server_security_test textile-query-server textile-query)
add_dependencies(service_mpi_test textile-query-server)
add_dependencies(service_catalogue_ranking_test textile-query-server textile-store)
add_dependencies(service_hostile_callers_test textile-query-server)
add_dependencies(service_memory_test textile-query-server)
add_dependencies(service_zoom_test textile-query-server textile-query textile-index)
add_dependencies(service_client_test textile-query-server textile-query textile-query-load
  textile-index)
if(TARGET textile_query_python)
  add_dependencies(service_client_test textile_query_python)
endif()
