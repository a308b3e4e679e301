#pragma once

#include <grpcpp/support/server_interceptor.h>

#include "indexer/serving/telemetry.h"

namespace textile::serving {

// Counts, times and logs every call of a gRPC server into a Telemetry without touching the
// handlers: the service and method from the call's path ("/textile.v1.QueryService/Search"),
// the status code's name, the serialised response bytes, the peer. The call's request id (the
// client's "x-request-id" metadata when usable, else a fresh one) goes back in the initial
// metadata as "x-request-id". A call that ends without a status sent (cancelled) is recorded
// as CANCELLED.
class RequestInterceptorFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RequestInterceptorFactory(Telemetry& telemetry) : telemetry_(telemetry) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

 private:
  Telemetry& telemetry_;
};

// gRPC's name of a status code ("OK", "NOT_FOUND", ...).
const char* StatusCodeName(grpc::StatusCode code);

}  // namespace textile::serving
