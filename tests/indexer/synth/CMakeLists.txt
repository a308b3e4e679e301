# One binary for the synth module; tests are named synth.Synth* and labelled synth
# (ctest -L synth, or ctest -R synth).
textile_add_test(NAME synth_test
  SRCS weave_pattern_test.cc heightfield_test.cc lights_test.cc capture_renderer_test.cc
       catalogue_writer_test.cc
  DEPS textile::synth textile::testing)
textile_add_test(NAME synth_calibration_renderer_test SRCS calibration_renderer_test.cc
  DEPS textile::synth textile::testing)
