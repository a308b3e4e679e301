# The calibration module against captures rendered by the synth module's calibration renderer.
textile_add_test(NAME calibration_test
  SRCS sphere_test.cc highlight_test.cc light_calibration_test.cc
  DEPS textile::calibration textile::synth textile::testing nlohmann_json::nlohmann_json)
