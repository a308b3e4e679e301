#include "query/web/web_server.h"

#include <chrono>

#include <httplib.h>

#include "query/web/embedded_files.h"

namespace textile::web {
namespace {

ApiRequest ToApiRequest(const httplib::Request& request) {
  ApiRequest out;
  out.body = request.body;
  out.content_type = request.get_header_value("Content-Type");
  for (const auto& [name, value] : request.params) out.params[name] = value;
  for (const auto& [name, part] : request.files) {
    if (name == "image" && !part.filename.empty()) {
      out.image = part.content;
      out.has_image = true;
    } else if (part.filename.empty()) {
      out.params[name] = part.content;
    }
  }
  return out;
}

}  // namespace

WebServer::WebServer(const WebServerOptions& options, ApiGateway& gateway, serving::Telemetry& telemetry)
    : options_(options), gateway_(gateway), telemetry_(telemetry), server_(std::make_unique<httplib::Server>()),
      listener_(std::make_unique<serving::HttpListener>(*server_)) {
  const int threads = options_.threads;
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(size_t(threads)); };
  server_->set_payload_max_length(options_.max_body_bytes);
  Route("GET", "/healthz", "GET /healthz",
        [this](const httplib::Request&, const ApiRequest& r) { return gateway_.Healthz(r); });
  Route("GET", "/api/samples", "GET /api/samples",
        [this](const httplib::Request&, const ApiRequest& r) { return gateway_.ListSamples(r); });
  Route("GET", R"(/api/samples/([^/]+)/thumbnail)", "GET /api/samples/{id}/thumbnail",
        [this](const httplib::Request& h, const ApiRequest& r) { return gateway_.Thumbnail(h.matches[1], r); });
  Route("GET", R"(/api/samples/([^/]+))", "GET /api/samples/{id}",
        [this](const httplib::Request& h, const ApiRequest& r) { return gateway_.GetSample(h.matches[1], r); });
  Route("POST", "/api/search", "POST /api/search",
        [this](const httplib::Request&, const ApiRequest& r) { return gateway_.Search(r); });
  Route("POST", "/api/render", "POST /api/render",
        [this](const httplib::Request&, const ApiRequest& r) { return gateway_.Render(r); });
  // The page's files; anything else under /api/ or elsewhere: 404 with a JSON body.
  Route("GET", R"(/[^/]*)", "GET /{file}", [](const httplib::Request& h, const ApiRequest&) {
    const EmbeddedFile* file = FindEmbeddedFile(h.path);
    if (!file) return ErrorReply(404, "NOT_FOUND", "no page at '" + h.path + "'");
    HttpReply reply{200, ContentTypeOf(file->path), std::string(file->bytes), {}};
    reply.headers["Cache-Control"] = "no-cache";
    return reply;
  });
  server_->set_error_handler([](const httplib::Request& request, httplib::Response& response) {
    if (!response.body.empty()) return;
    const std::string text = response.status == 413 ? "the request body is over the size limit"
                             : response.status == 404 ? "no route " + request.method + " " + request.path
                                                      : "request refused";
    const HttpReply reply = ErrorReply(response.status, std::to_string(response.status), text);
    response.set_content(reply.body, reply.content_type);
  });
}

WebServer::~WebServer() { Stop(); }

void WebServer::Route(const std::string& verb, const std::string& pattern, const std::string& name,
                      Handler handler) {
  auto answer = [this, name, handler](const httplib::Request& request, httplib::Response& response) {
    Answer(name, handler, request, response);
  };
  if (verb == "GET")
    server_->Get(pattern, answer);
  else
    server_->Post(pattern, answer);
}

void WebServer::Answer(const std::string& name, const Handler& handler, const httplib::Request& request,
                       httplib::Response& response) {
  const auto start = std::chrono::steady_clock::now();
  telemetry_.RequestStarted();
  ApiRequest api = ToApiRequest(request);
  api.request_id = serving::Telemetry::RequestId(request.get_header_value("X-Request-Id"));
  HttpReply reply;
  try {
    reply = handler(request, api);
  } catch (const std::exception& e) {
    reply = ErrorReply(500, "INTERNAL", std::string("textile-web: ") + e.what());
  }
  response.status = reply.status;
  for (const auto& [header, value] : reply.headers) response.set_header(header, value);
  response.set_header("X-Request-Id", api.request_id);
  response.set_content(std::move(reply.body), reply.content_type);
  serving::RequestRecord record;
  record.service = "http";
  record.method = name;
  record.peer = request.remote_addr + ":" + std::to_string(request.remote_port);
  record.code = std::to_string(response.status);
  record.bytes = int64_t(response.body.size());
  record.request_id = api.request_id;
  record.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  telemetry_.Record(record);
}

std::string WebServer::Start() { return listener_->Start(options_.listen, "--listen"); }

void WebServer::Stop() { listener_->Stop(); }

}  // namespace textile::web
