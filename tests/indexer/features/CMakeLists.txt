foreach(name feature_vector reference distance rotation bad_input filter_bank brodatz tool)
  textile_add_test(NAME features_${name}_test SRCS ${name}_test.cc DEPS textile::features
    nlohmann_json::nlohmann_json)
endforeach()
