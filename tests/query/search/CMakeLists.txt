# Exactness against brute force over real feature catalogues of procedural textures.
textile_add_test(NAME search_searcher_test SRCS searcher_test.cc
  DEPS textile::search textile::testing_query)
