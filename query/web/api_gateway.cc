#include "query/web/api_gateway.h"

#include <chrono>

#include <google/protobuf/util/json_util.h>
#include <nlohmann/json.hpp>

#include "indexer/serving/request_interceptor.h"

namespace textile::web {
namespace {

using google::protobuf::Message;
using nlohmann::json;

std::string ToJson(const Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  (void)google::protobuf::util::MessageToJsonString(message, &out, options);
  return out;
}

// Parses `text` into *message; the mapping's own message (it names the field) on failure.
bool FromJson(const std::string& text, Message* message, std::string* error) {
  const auto status = google::protobuf::util::JsonStringToMessage(text, message);
  if (status.ok()) return true;
  *error = "bad " + message->GetDescriptor()->name() + " JSON: " + std::string(status.message());
  return false;
}

HttpReply JsonReply(const Message& message) { return HttpReply{200, "application/json", ToJson(message), {}}; }

HttpReply StatusReply(const grpc::Status& status, const std::string& backend) {
  return ErrorReply(HttpStatusOf(status.error_code()), serving::StatusCodeName(status.error_code()),
                    status.error_message(), backend);
}

std::string Param(const ApiRequest& request, const std::string& name) {
  auto it = request.params.find(name);
  return it == request.params.end() ? "" : it->second;
}

// A multipart form's text fields as the JSON mapping of a SearchRequest: numbers may be
// strings there; true/false become booleans.
json FormFields(const ApiRequest& request) {
  json fields = json::object();
  for (const auto& [name, value] : request.params)
    fields[name] = value == "true" ? json(true) : value == "false" ? json(false) : json(value);
  return fields;
}

}  // namespace

int HttpStatusOf(grpc::StatusCode code) {
  switch (code) {
    case grpc::OK: return 200;
    case grpc::INVALID_ARGUMENT:
    case grpc::OUT_OF_RANGE:
    case grpc::FAILED_PRECONDITION: return 400;
    case grpc::NOT_FOUND: return 404;
    case grpc::RESOURCE_EXHAUSTED: return 429;
    case grpc::UNAVAILABLE:
    case grpc::CANCELLED: return 503;
    case grpc::DEADLINE_EXCEEDED: return 504;
    case grpc::UNAUTHENTICATED:
    case grpc::PERMISSION_DENIED: return 502;
    default: return 500;
  }
}

HttpReply ErrorReply(int status, const std::string& code, const std::string& message,
                     const std::string& backend) {
  json body = {{"error", message}, {"code", code}};
  if (!backend.empty()) body["backend"] = backend;
  return HttpReply{status, "application/json", body.dump(-1, ' ', false, json::error_handler_t::replace), {}};
}

ApiGateway::ApiGateway(std::shared_ptr<grpc::Channel> query, std::shared_ptr<grpc::Channel> render,
                       double timeout_s)
    : query_(v1::QueryService::NewStub(query)),
      render_(v1::RenderService::NewStub(render)),
      query_health_(grpc::health::v1::Health::NewStub(query)),
      render_health_(grpc::health::v1::Health::NewStub(render)),
      timeout_s_(timeout_s) {}

std::unique_ptr<grpc::ClientContext> ApiGateway::Context(const ApiRequest& request) const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(std::chrono::system_clock::now() +
                        std::chrono::milliseconds(int64_t(timeout_s_ * 1000)));
  if (!request.request_id.empty()) context->AddMetadata("x-request-id", request.request_id);
  return context;
}

HttpReply ApiGateway::Healthz(const ApiRequest& request) {
  const auto check = [&](grpc::health::v1::Health::Stub& stub) -> std::string {
    grpc::health::v1::HealthCheckRequest ask;
    grpc::health::v1::HealthCheckResponse answer;
    auto context = Context(request);
    context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
    const grpc::Status status = stub.Check(context.get(), ask, &answer);
    if (!status.ok()) return std::string(serving::StatusCodeName(status.error_code())) + ": " + status.error_message();
    return grpc::health::v1::HealthCheckResponse::ServingStatus_Name(answer.status());
  };
  const std::string query = check(*query_health_), render = check(*render_health_);
  const bool serving = query == "SERVING" && render == "SERVING";
  const json body = {{"status", serving ? "SERVING" : "NOT_SERVING"}, {"query", query}, {"render", render}};
  return HttpReply{serving ? 200 : 503, "application/json", body.dump(), {}};
}

HttpReply ApiGateway::ListSamples(const ApiRequest& request) {
  // The query string in the mapping too: {"offset": "20", "limit": "10"}.
  json fields = json::object();
  for (const char* name : {"offset", "limit"})
    if (!Param(request, name).empty()) fields[name] = Param(request, name);
  v1::ListSamplesRequest ask;
  std::string error;
  if (!FromJson(fields.dump(), &ask, &error)) return ErrorReply(400, "INVALID_ARGUMENT", error);
  v1::ListSamplesResponse answer;
  const grpc::Status status = query_->ListSamples(Context(request).get(), ask, &answer);
  return status.ok() ? JsonReply(answer) : StatusReply(status, "query");
}

HttpReply ApiGateway::GetSample(const std::string& id, const ApiRequest& request) {
  v1::GetSampleRequest ask;
  ask.set_id(id);
  v1::Sample answer;
  const grpc::Status status = query_->GetSample(Context(request).get(), ask, &answer);
  return status.ok() ? JsonReply(answer) : StatusReply(status, "query");
}

HttpReply ApiGateway::Search(const ApiRequest& request) {
  v1::SearchRequest ask;
  std::string error;
  const bool form = request.content_type.rfind("multipart/form-data", 0) == 0;
  if (form && !request.has_image)
    return ErrorReply(400, "INVALID_ARGUMENT", "the multipart search has no 'image' file");
  if (!FromJson(form ? FormFields(request).dump() : request.body, &ask, &error))
    return ErrorReply(400, "INVALID_ARGUMENT", error);
  if (form) ask.set_image(request.image);
  v1::SearchResponse answer;
  const grpc::Status status = query_->Search(Context(request).get(), ask, &answer);
  return status.ok() ? JsonReply(answer) : StatusReply(status, "query");
}

HttpReply ApiGateway::RenderCall(const v1::RenderRequest& view, const std::string& match_id,
                                 const ApiRequest& request) {
  v1::RenderResponse answer;
  grpc::Status status;
  if (match_id.empty()) {
    status = render_->Render(Context(request).get(), view, &answer);
  } else {
    v1::SideBySideRequest pair;
    *pair.mutable_view() = view;
    pair.set_match_id(match_id);
    pair.set_rotation_deg(view.rotation_deg());
    status = render_->RenderSideBySide(Context(request).get(), pair, &answer);
  }
  if (!status.ok()) return StatusReply(status, "render");
  HttpReply reply{200, "image/png", answer.png(), {}};
  reply.headers["X-Render-Cached"] = answer.cached() ? "true" : "false";
  reply.headers["X-Render-Ms"] = std::to_string(answer.timings().total_ms());
  return reply;
}

HttpReply ApiGateway::Render(const ApiRequest& request) {
  // "match_id" is the side-by-side request's field beside the view's own fields.
  json body = json::parse(request.body, nullptr, false);
  if (body.is_discarded() || !body.is_object())
    return ErrorReply(400, "INVALID_ARGUMENT", "the render request is not a JSON object");
  std::string match_id;
  if (body.contains("match_id")) {
    if (!body["match_id"].is_string())
      return ErrorReply(400, "INVALID_ARGUMENT", "match_id is not a string");
    match_id = body["match_id"].get<std::string>();
    body.erase("match_id");
    if (match_id.empty()) return ErrorReply(400, "INVALID_ARGUMENT", "match_id is empty");
  }
  v1::RenderRequest view;
  std::string error;
  if (!FromJson(body.dump(), &view, &error)) return ErrorReply(400, "INVALID_ARGUMENT", error);
  return RenderCall(view, match_id, request);
}

HttpReply ApiGateway::Thumbnail(const std::string& id, const ApiRequest& request) {
  int size = 160;
  if (const std::string text = Param(request, "size"); !text.empty()) {
    size_t used = 0;
    try {
      size = std::stoi(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || size < 16 || size > 512)
      return ErrorReply(400, "INVALID_ARGUMENT", "size '" + text + "' is not a number in 16..512");
  }
  v1::RenderRequest view;
  view.set_sample_id(id);
  view.mutable_camera()->set_top(true);
  view.set_mode("texture");
  view.set_width(size);
  view.set_height(size);
  HttpReply reply = RenderCall(view, "", request);
  if (reply.status == 200) reply.headers["Cache-Control"] = "max-age=300";
  return reply;
}

}  // namespace textile::web
