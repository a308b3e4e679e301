# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, a command runner, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc command_runner.cc temp_dir.cc
  DEPS textile::core opencv_core GTest::gtest)
textile_add_test(NAME command_runner_test SRCS command_runner_test.cc DEPS textile::testing)
