#include "indexer/serving/request_interceptor.h"

#include <chrono>

#include <grpcpp/server_context.h>

namespace textile::serving {
namespace {

using grpc::experimental::InterceptionHookPoints;

class RequestInterceptor : public grpc::experimental::Interceptor {
 public:
  RequestInterceptor(Telemetry& telemetry, grpc::experimental::ServerRpcInfo* info)
      : telemetry_(telemetry), info_(info) {
    const std::string path = info->method() ? info->method() : "";
    const size_t slash = path.rfind('/');
    record_.service = slash != std::string::npos && slash > 0 ? path.substr(1, slash - 1) : path;
    record_.method = slash != std::string::npos ? path.substr(slash + 1) : path;
    telemetry_.RequestStarted();
  }
  ~RequestInterceptor() override {
    if (!recorded_) Finish("CANCELLED");
  }

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      std::string offered;
      if (auto* metadata = methods->GetRecvInitialMetadata()) {
        auto id = metadata->find("x-request-id");
        if (id != metadata->end()) offered.assign(id->second.data(), id->second.size());
      }
      record_.request_id = Telemetry::RequestId(offered);
      if (info_->server_context()) record_.peer = info_->server_context()->peer();
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      if (record_.request_id.empty()) record_.request_id = Telemetry::RequestId();
      methods->GetSendInitialMetadata()->emplace("x-request-id", record_.request_id);
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_MESSAGE)) {
      if (auto* buffer = methods->GetSerializedSendMessage()) record_.bytes += int64_t(buffer->Length());
    }
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS))
      Finish(StatusCodeName(methods->GetSendStatus().error_code()));
    methods->Proceed();
  }

 private:
  void Finish(const char* code) {
    recorded_ = true;
    record_.code = code;
    record_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
    telemetry_.Record(record_);
  }

  Telemetry& telemetry_;
  grpc::experimental::ServerRpcInfo* info_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  RequestRecord record_;
  bool recorded_ = false;
};

}  // namespace

grpc::experimental::Interceptor* RequestInterceptorFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  return new RequestInterceptor(telemetry_, info);
}

const char* StatusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::OK: return "OK";
    case grpc::CANCELLED: return "CANCELLED";
    case grpc::UNKNOWN: return "UNKNOWN";
    case grpc::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::NOT_FOUND: return "NOT_FOUND";
    case grpc::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::ABORTED: return "ABORTED";
    case grpc::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::INTERNAL: return "INTERNAL";
    case grpc::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::DATA_LOSS: return "DATA_LOSS";
    case grpc::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

}  // namespace textile::serving
