# The query module's programs (build/bin/).
textile_add_executable(NAME textile-fusion-study SRCS textile_fusion_study_main.cc
  DEPS textile::eval textile::query_eval textile::features textile::photometric textile::io textile::tool_flags
       nlohmann_json::nlohmann_json)
