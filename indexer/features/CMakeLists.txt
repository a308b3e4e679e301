textile_add_library(NAME features
  SRCS feature_vector.cc filter_spec.cc spectrum.cc channels.cc histogram.cc ring.cc wedge.cc
       gabor.cc schmid.cc leung_malik.cc mr8.cc mr4.cc polarogram.cc combined.cc filter_set.cc
       vector_assembly.cc feature_extractor.cc reference_extractor.cc distance.cc
       feature_json.cc filter_drawing.cc procedural_texture.cc
  DEPS textile::core textile::fftw nlohmann_json::nlohmann_json opencv_core opencv_imgproc
       opencv_imgcodecs)

textile_add_executable(NAME textile-features
  SRCS textile_features_main.cc surface_from_path.cc
  DEPS textile::features CLI11::CLI11)
# Photometric directories go through textile::photometric::Reconstruct once that library is in
# the tree (it is configured before this module); without it they are a clear per-sample error.
if(TARGET textile::photometric)
  target_link_libraries(textile-features PRIVATE textile::photometric)
  target_compile_definitions(textile-features PRIVATE TEXTILE_HAVE_PHOTOMETRIC=1)
endif()

textile_add_benchmark(NAME features_benchmark
  SRCS features_benchmark.cc
  DEPS textile::features)
