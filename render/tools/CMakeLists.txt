# The render worker's programs (build/bin/).
textile_add_executable(NAME textile-render-server SRCS textile_render_server_main.cc
  DEPS textile::render textile::serving CLI11::CLI11)
textile_add_executable(NAME textile-render SRCS textile_render_main.cc
  DEPS textile::render textile::serving textile::tool_flags CLI11::CLI11)
textile_add_executable(NAME textile-render-bench SRCS textile_render_bench_main.cc
  DEPS textile::render textile::core textile::testing_render CLI11::CLI11 nlohmann_json::nlohmann_json)
