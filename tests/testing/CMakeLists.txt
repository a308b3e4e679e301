# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc
  DEPS textile::core opencv_core)
# Maps, stores and child processes for the render tests.
textile_add_library(NAME testing_render
  SRCS render_maps.cc child_process.cc
  DEPS textile::testing textile::store textile::render)
