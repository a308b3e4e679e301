# textile::tables: feature tables in memory and their exact offset-invariant index.
textile_add_library(NAME tables
  SRCS table_layout.cc feature_table.cc feature_record.cc projection.cc cluster_index.cc
       segment.cc snapshot.cc
  DEPS textile::ranking textile::features opencv_core PkgConfig::XXHASH)
