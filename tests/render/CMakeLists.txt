textile_add_test(NAME render_top_view_test SRCS top_view_test.cc DEPS textile::render textile::testing_render)
