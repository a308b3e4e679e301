# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, a command runner, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc command_runner.cc temp_dir.cc
  DEPS textile::core opencv_core GTest::gtest)
textile_add_test(NAME command_runner_test SRCS command_runner_test.cc DEPS textile::testing)

# Query tests: real feature catalogues of procedural textures, committed like textile-index does.
textile_add_library(NAME testing_query
  SRCS feature_catalogue.cc server_process.cc
  DEPS textile::testing textile::features textile::index textile::store)
