# The query module's programs run for real: textile-fusion-study, textile-eval, and
# deploy/eval_query_check.sh (the report's figures through the real service) on tiny sets.
textile_add_test(NAME query_fusion_study_tool_test SRCS fusion_study_tool_test.cc
  DEPS textile::eval textile::features textile::photometric textile::io textile::testing
       nlohmann_json::nlohmann_json)
add_dependencies(query_fusion_study_tool_test textile-fusion-study textile-synth)
# Real data (../shared/data): the default fusion's figures against their goals.
textile_add_test(NAME query_accuracy_test SRCS accuracy_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(query_accuracy_test textile-fusion-study)
textile_add_test(NAME query_eval_tool_test SRCS eval_tool_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json)
add_dependencies(query_eval_tool_test textile-eval textile-fusion-study textile-synth)
textile_add_test(NAME query_eval_query_check_test SRCS eval_query_check_test.cc
  DEPS textile::testing nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
add_dependencies(query_eval_query_check_test textile-eval textile-eval-check textile-index
  textile-query-server textile-query)
