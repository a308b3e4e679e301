#pragma once

#include <map>
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "proto/grpc_health.grpc.pb.h"
#include "proto/textile/v1/query.grpc.pb.h"
#include "proto/textile/v1/render.grpc.pb.h"

namespace textile::web {

// An HTTP answer: the status, its Content-Type and body, extra headers.
struct HttpReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::map<std::string, std::string> headers;
};

// What one HTTP request carries to the gateway, transport aside.
struct ApiRequest {
  std::string body;
  std::string content_type;
  std::map<std::string, std::string> params;  // query string and text form fields
  std::string image;                          // a multipart upload's `image` file
  bool has_image = false;
  std::string request_id;                     // forwarded as the backends' "x-request-id"
};

// The JSON API of textile-web (docs/web.md) on the two gRPC services, every message through
// protobuf's JSON mapping (field names as in the .proto files, default values printed). A
// backend's status becomes the HTTP status (HttpStatusOf) with the body
// {"error": MESSAGE, "code": "NOT_FOUND", "backend": "query"|"render"}; a body that does not
// parse is 400 naming the field or the cause.
class ApiGateway {
 public:
  ApiGateway(std::shared_ptr<grpc::Channel> query, std::shared_ptr<grpc::Channel> render,
             double timeout_s);

  // {"status": "SERVING"|"NOT_SERVING", "query": STATUS, "render": STATUS}; 503 unless both serve.
  HttpReply Healthz(const ApiRequest& request);
  HttpReply ListSamples(const ApiRequest& request);  // params offset, limit
  HttpReply GetSample(const std::string& id, const ApiRequest& request);
  // A SearchRequest in JSON, or a multipart form: `image` file and text fields of the mapping
  // (k, method, data, fusion, exclude_self, ...).
  HttpReply Search(const ApiRequest& request);
  // A RenderRequest in JSON; with "match_id" (and "rotation_deg") the side-by-side view.
  // Answers image/png.
  HttpReply Render(const ApiRequest& request);
  // The sample's top view, texture only, size x size (param size, 16..512, default 160).
  HttpReply Thumbnail(const std::string& id, const ApiRequest& request);

 private:
  std::unique_ptr<grpc::ClientContext> Context(const ApiRequest& request) const;
  HttpReply RenderCall(const v1::RenderRequest& view, const std::string& match_id,
                       const ApiRequest& request);

  std::unique_ptr<v1::QueryService::Stub> query_;
  std::unique_ptr<v1::RenderService::Stub> render_;
  std::unique_ptr<grpc::health::v1::Health::Stub> query_health_, render_health_;
  double timeout_s_;
};

// The HTTP status of a backend's gRPC status: INVALID_ARGUMENT, OUT_OF_RANGE and
// FAILED_PRECONDITION 400, NOT_FOUND 404, RESOURCE_EXHAUSTED 429, UNAVAILABLE and CANCELLED 503,
// DEADLINE_EXCEEDED 504, UNAUTHENTICATED and PERMISSION_DENIED 502 (textile-web's own
// credentials refused), others 500.
int HttpStatusOf(grpc::StatusCode code);

// {"error": message, "code": code, "backend": backend} with `status`.
HttpReply ErrorReply(int status, const std::string& code, const std::string& message,
                     const std::string& backend = "");

}  // namespace textile::web
