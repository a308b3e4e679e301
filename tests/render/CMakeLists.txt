textile_add_test(NAME render_top_view_test SRCS top_view_test.cc DEPS textile::render textile::testing_render)
textile_add_test(NAME render_cpu_reference_test SRCS cpu_reference_test.cc DEPS textile::render textile::testing_render)
textile_add_test(NAME render_service_test SRCS render_service_test.cc
  DEPS textile::render textile::testing_render textile::testing_grpc)
# The service test runs the server's binary.
add_dependencies(render_service_test textile-render-server)
