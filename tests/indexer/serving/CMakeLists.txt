textile_add_test(NAME serving_host_port_test SRCS host_port_test.cc DEPS textile::serving)
textile_add_test(NAME serving_bearer_tokens_test SRCS bearer_tokens_test.cc DEPS textile::serving textile::testing)
textile_add_test(NAME serving_credentials_test SRCS credentials_test.cc DEPS textile::serving textile::testing)
textile_add_test(NAME serving_access_log_test SRCS access_log_test.cc
  DEPS textile::serving textile::testing nlohmann_json::nlohmann_json)
textile_add_test(NAME serving_telemetry_test SRCS telemetry_test.cc DEPS textile::serving PkgConfig::HTTPLIB)
