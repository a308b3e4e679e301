# textile::testing (test-only code and helpers) first, then one folder per source module.
add_subdirectory(testing)
add_subdirectory(indexer)
add_subdirectory(render)
