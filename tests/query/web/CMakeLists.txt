# textile-web end to end: the three servers on a store textile-index writes; HTTP, headless
# Chromium (browser_check.py over the DevTools protocol), promtool.
textile_add_test(NAME query_web_test SRCS textile_web_test.cc PREFIX web LABELS "query;web"
  DEPS textile::testing_query PkgConfig::HTTPLIB nlohmann_json::nlohmann_json opencv_imgcodecs)
add_dependencies(query_web_test textile-web textile-query-server textile-render-server textile-synth
  textile-index)
