# textile::query_service: the store followed into snapshots, searches run in one process or on
# MPI shards, and the gRPC service and its client (docs/query.md).
textile_add_library(NAME query_service
  SRCS api_convert.cc shard.cc catalogue_loader.cc serving_catalogue.cc worker_pool.cc search_engine.cc
       local_engine.cc mpi_collectives.cc shard_codec.cc shard_node.cc mpi_engine.cc query_service.cc
       sample_listing.cc
       query_client.cc
  DEPS textile::search textile::tables textile::store textile::features textile::serving
       textile::io textile::query_proto textile::query_shard_proto
       gRPC::grpc++ gRPC::grpc++_reflection MPI::MPI_CXX opencv_core PkgConfig::XXHASH)
