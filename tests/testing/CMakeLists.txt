# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc temp_dir.cc
  DEPS textile::core opencv_core GTest::gtest)
