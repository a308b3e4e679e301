textile_add_library(NAME features
  SRCS feature_vector.cc filter_spec.cc spectrum.cc channels.cc histogram.cc ring.cc wedge.cc
       gabor.cc schmid.cc leung_malik.cc mr8.cc mr4.cc polarogram.cc combined.cc filter_set.cc
       local_binary_pattern.cc completed_lbp.cc vector_assembly.cc feature_extractor.cc
       reference_extractor.cc distance.cc feature_json.cc filter_drawing.cc feature_proto.cc
       featurise.cc
  DEPS textile::core textile::fftw textile::proto nlohmann_json::nlohmann_json opencv_core opencv_imgproc
       opencv_imgcodecs)
