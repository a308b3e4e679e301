# textile::testing: code only tests and benchmarks use (exact procedural textures, synthetic
# captures, a command runner, MPI and catalogue helpers), never linked into a product.
textile_add_library(NAME testing
  SRCS procedural_texture.cc command_runner.cc temp_dir.cc tls_certificates.cc
  DEPS textile::core opencv_core GTest::gtest)
# Every test's main (gtest_main.cc: a failed SetUpTestSuite fails, it is not a skip).
add_library(textile_gtest_main OBJECT gtest_main.cc)
target_link_libraries(textile_gtest_main PUBLIC GTest::gtest)
textile_add_test(NAME command_runner_test SRCS command_runner_test.cc DEPS textile::testing)
# Maps and stores for the render tests, and servers they start (child_process: read its stdout,
# signal it).
textile_add_library(NAME testing_render
  SRCS render_maps.cc child_process.cc
  DEPS textile::testing textile::store textile::render)
# Clients of gRPC's standard health (proto/grpc_health.proto, shared with textile-web) and
# reflection services (tests check servers with them).
add_library(textile_testing_grpc grpc_reflection_client.proto)
add_library(textile::testing_grpc ALIAS textile_testing_grpc)
target_link_libraries(textile_testing_grpc PUBLIC protobuf::libprotobuf gRPC::grpc++
  textile::grpc_health_proto)
target_include_directories(textile_testing_grpc PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET textile_testing_grpc LANGUAGE cpp)
protobuf_generate(TARGET textile_testing_grpc LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>")

# Query tests: real feature catalogues of procedural textures, committed like textile-index does.
textile_add_library(NAME testing_query
  SRCS feature_catalogue.cc server_process.cc
  DEPS textile::testing textile::features textile::store)
