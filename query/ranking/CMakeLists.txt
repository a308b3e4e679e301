# textile::ranking: D = sum w d / s over a ranking's tables and the transforms of stored vectors
# (docs/query.md, "Fused ranking"); the evaluation and the query service rank with it.
textile_add_library(NAME ranking
  SRCS distance_transform.cc fusion_defaults.cc catalogue_ranking.cc
  DEPS textile::features
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
