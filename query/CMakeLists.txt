# Ranking metrics and fusion (the query service's fused ranking; reused by evaluation).
textile_add_library(NAME query_eval
  SRCS distance_transform.cc fusion_defaults.cc retrieval_metrics.cc
  DEPS textile::features)

# textile::query: exact offset-invariant search over the feature store, served over gRPC
# (README, "Query service").
textile_add_library(NAME query
  SRCS table_layout.cc feature_table.cc feature_record.cc projection.cc cluster_index.cc segment.cc snapshot.cc shard.cc
       fusion.cc searcher.cc catalogue_loader.cc query_featurizer.cc search_plan.cc
       worker_pool.cc serving_catalogue.cc search_engine.cc local_engine.cc mpi_engine.cc query_service.cc
       sample_listing.cc
       query_client.cc
  DEPS textile::store textile::features textile::index textile::photometric textile::query_eval textile::serving
       textile::query_proto textile::query_shard_proto
       gRPC::grpc++ gRPC::grpc++_reflection MPI::MPI_CXX opencv_core PkgConfig::XXHASH)
add_subdirectory(eval)
add_subdirectory(tools)
add_subdirectory(web)
