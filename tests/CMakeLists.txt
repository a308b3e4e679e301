add_subdirectory(indexer)
