# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc
  DEPS textile::core opencv_core)

# Query tests: real feature catalogues of procedural textures, committed like textile-index does.
textile_add_library(NAME testing_query
  SRCS feature_catalogue.cc
  DEPS textile::testing textile::features textile::index textile::store)
