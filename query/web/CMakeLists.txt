# textile::web: the catalogue browser's server (docs/web.md): the page of static/ compiled into
# the binary, a JSON API on the query and render services, over cpp-httplib.
set(static_files index.html app.js style.css)
set(static_sources ${static_files})
list(TRANSFORM static_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/static/)
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_files_data.cc)
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DSRC_DIR=${CMAKE_CURRENT_SOURCE_DIR}/static "-DFILES=${static_files}"
          -DOUT=${embedded} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${static_sources} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding query/web/static/" VERBATIM)
textile_add_library(NAME web
  SRCS embedded_files.cc ${embedded} api_gateway.cc web_server.cc
  DEPS textile::serving textile::query_proto textile::render_proto textile::grpc_health_proto
  PRIVATE_DEPS PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
textile_add_executable(NAME textile-web SRCS textile_web_main.cc DEPS textile::web CLI11::CLI11)
