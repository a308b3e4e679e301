# textile::query: exact offset-invariant search over the feature store, served over gRPC
# (README, "Query service").
textile_add_library(NAME query
  SRCS table_layout.cc feature_table.cc cluster_index.cc segment.cc snapshot.cc shard.cc
       fusion.cc searcher.cc catalogue_loader.cc
  DEPS textile::store textile::features textile::index textile::query_proto opencv_core)

add_subdirectory(tools)
