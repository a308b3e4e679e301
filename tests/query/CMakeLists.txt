# One folder per query/ layer; cases are discovered as ctest tests labelled with the layer and
# "query" (`ctest -L query`).
foreach(layer ranking tables search service eval tools web)
  add_subdirectory(${layer})
endforeach()
