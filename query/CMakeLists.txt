# query/, one library per layer, each depending only on the layers above it in this list:
#   ranking  the fusion contract and distance transforms (shared by evaluation and the service)
#   tables   loaded tables and their exact index (layouts, rows, projection, clusters, segments,
#            snapshots)
#   search   searches over a snapshot (fusion over loaded tables, searcher, plans, the query
#            featurizer)
#   service  where searches run and how they are served (loaders, local and MPI engines, shards,
#            worker pool, gRPC service, client)
#   eval     the evaluation behind textile-eval and textile-fusion-study
#   web      textile-web: the catalogue in a browser and a JSON API over the two services
foreach(layer ranking tables search service eval tools web)
  add_subdirectory(${layer})
endforeach()
