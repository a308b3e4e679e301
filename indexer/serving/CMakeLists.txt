# textile::serving: what every textile gRPC server and client does the same way (docs/operations.md,
# "Who may call" and "Limits"): TLS, mutual TLS and bearer-token credentials from one set of flags,
# the listen/health/reflection/SIGTERM-drain lifetime, the server-side cap on a call's duration,
# and what an operator watches (docs/operations.md, "Metrics"): Prometheus metrics on /metrics and
# the access log, every call counted by one gRPC interceptor.
textile_add_library(NAME serving
  SRCS host_port.cc bearer_tokens.cc server_credentials.cc channel_credentials.cc grpc_server.cc
       access_log.cc http_listener.cc metrics_endpoint.cc telemetry.cc request_interceptor.cc
  DEPS textile::core gRPC::grpc++ CLI11::CLI11 prometheus-cpp::core
  PRIVATE_DEPS gRPC::grpc++_reflection OpenSSL::Crypto PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
