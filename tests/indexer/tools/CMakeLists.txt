textile_add_test(NAME tools_reconstruct_flags_test SRCS reconstruct_flags_test.cc
  DEPS textile::tool_flags)
add_dependencies(tools_reconstruct_flags_test textile-reconstruct textile-features textile-index)
