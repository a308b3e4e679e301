# textile::search: exact / approximate / brute-force search over a snapshot, planned from a
# request; uploads featurised by the indexer's own code.
textile_add_library(NAME search
  SRCS fusion.cc searcher.cc search_plan.cc query_featurizer.cc
  DEPS textile::tables textile::ranking textile::features textile::photometric textile::query_proto)
