# Each file is one gtest executable; its cases are discovered as ctest tests labelled "features"
# (`ctest -L features` runs this module's tests).
foreach(name feature_vector feature_extractor reference distance rotation bad_input filter_bank brodatz
    local_binary_pattern)
  textile_add_test(NAME features_${name}_test SRCS ${name}_test.cc
    DEPS textile::features textile::photometric textile::testing nlohmann_json::nlohmann_json)
endforeach()
