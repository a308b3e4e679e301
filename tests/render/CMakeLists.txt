textile_add_test(NAME render_top_view_test SRCS top_view_test.cc DEPS textile::render textile::testing_render)
textile_add_test(NAME render_cpu_reference_test SRCS cpu_reference_test.cc DEPS textile::render textile::testing_render)
textile_add_test(NAME render_service_test SRCS render_service_test.cc
  DEPS textile::render textile::testing_render textile::testing_grpc)
# The service test runs the server's binary.
add_dependencies(render_service_test textile-render-server)
textile_add_test(NAME render_geometry_test SRCS geometry_test.cc DEPS textile::render)
textile_add_test(NAME render_request_test SRCS render_request_test.cc DEPS textile::render)
textile_add_test(NAME render_cache_test SRCS render_cache_test.cc DEPS textile::render)
textile_add_test(NAME render_png_encoding_test SRCS png_encoding_test.cc DEPS textile::render opencv_imgcodecs opencv_imgproc)
textile_add_test(NAME render_textile_render_test SRCS textile_render_test.cc
  DEPS textile::render textile::io textile::testing_render)
add_dependencies(render_textile_render_test textile-render textile-render-server)
textile_add_test(NAME render_egl_context_test SRCS egl_context_test.cc DEPS textile::render)
textile_add_test(NAME render_textile_render_bench_test SRCS textile_render_bench_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(render_textile_render_bench_test textile-render-bench)
