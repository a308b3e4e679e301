# Each file is one gtest executable (its cases are discovered as ctest tests, label "features").
# The discovered names are the gtest names, so each executable is also registered whole as
# "features_<name>_test": `ctest -R features` then runs this module's tests.
foreach(name feature_vector feature_extractor reference distance rotation bad_input filter_bank brodatz tool)
  textile_add_test(NAME features_${name}_test SRCS ${name}_test.cc
    DEPS textile::features nlohmann_json::nlohmann_json LABELS features)
  add_test(NAME features_${name}_test COMMAND features_${name}_test
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(features_${name}_test PROPERTIES TIMEOUT 300 LABELS features)
endforeach()
# The tool test runs the executable.
add_dependencies(features_tool_test textile-features)
