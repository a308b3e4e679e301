# Ranking metrics and fusion (the query service's fused ranking; reused by evaluation).
textile_add_library(NAME query_eval
  SRCS distance_transform.cc fusion_defaults.cc retrieval_metrics.cc
  DEPS textile::features)
add_subdirectory(eval)
add_subdirectory(tools)
