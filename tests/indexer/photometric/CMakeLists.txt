textile_add_test(NAME photometric_stereo_test SRCS photometric_stereo_test.cc DEPS textile::photometric)
textile_add_test(NAME integration_test SRCS integration_test.cc DEPS textile::photometric)
textile_add_test(NAME diligent_test SRCS diligent_test.cc DEPS textile::photometric)
textile_add_test(NAME reconstruct_tool_test SRCS reconstruct_tool_test.cc DEPS textile::photometric)
