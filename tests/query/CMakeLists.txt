# Query service tests (`ctest -L query`): exactness against brute force, the loader and its
# catch-up, the gRPC server started for real on port 0, MPI shards with real mpirun.
foreach(name searcher)
  textile_add_test(NAME query_${name}_test SRCS ${name}_test.cc
    DEPS textile::query textile::testing_query)
endforeach()
