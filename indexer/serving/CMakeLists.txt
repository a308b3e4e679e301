# textile::serving: what every textile gRPC server and client does the same way (docs/operations.md,
# "Who may call" and "Limits"): TLS, mutual TLS and bearer-token credentials from one set of flags,
# the listen/health/reflection/SIGTERM-drain lifetime, and the server-side cap on a call's duration.
textile_add_library(NAME serving
  SRCS host_port.cc bearer_tokens.cc server_credentials.cc channel_credentials.cc grpc_server.cc
  DEPS textile::core gRPC::grpc++ CLI11::CLI11
  PRIVATE_DEPS gRPC::grpc++_reflection OpenSSL::Crypto)
