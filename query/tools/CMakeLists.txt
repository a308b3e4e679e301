# The query module's programs (build/bin/).
textile_add_executable(NAME textile-fusion-study SRCS textile_fusion_study_main.cc
  DEPS textile::eval textile::query_eval textile::features textile::photometric textile::io textile::tool_flags
       nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-eval SRCS textile_eval_main.cc
  DEPS textile::eval textile::tool_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
