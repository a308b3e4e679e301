#pragma once

#include <functional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "proto/textile/v1/render.grpc.pb.h"
#include "render/previewer.h"

namespace textile::render {

// textile.v1.RenderService over a Previewer. Status codes: INVALID_ARGUMENT (bad request),
// NOT_FOUND (unknown sample), UNAVAILABLE (no EGL display), RESOURCE_EXHAUSTED (queue full),
// DEADLINE_EXCEEDED or CANCELLED (abandoned render), DATA_LOSS (unreadable stored maps),
// INTERNAL (a renderer failure). Messages name the sample and the cause. A render is given up
// at the client's deadline, and at the latest max_call_s after it arrived (serving::CallDeadline).
// A feature store that cannot be read (corrupt files, an I/O error, a store that could not be
// opened) answers DATA_LOSS with the store's message and calls on_store_error with it (the
// server turns its health to NOT_SERVING); the call ends, the server goes on.
class RenderServiceImpl final : public v1::RenderService::Service {
 public:
  explicit RenderServiceImpl(Previewer& previewer, double max_call_s = 0,
                             std::function<void(const std::string&)> on_store_error = {})
      : previewer_(previewer), max_call_s_(max_call_s), on_store_error_(std::move(on_store_error)) {}

  grpc::Status Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                      v1::RenderResponse* response) override;
  grpc::Status RenderSideBySide(grpc::ServerContext* context, const v1::SideBySideRequest* request,
                                v1::RenderResponse* response) override;

 private:
  template <typename Call>
  grpc::Status Serve(grpc::ServerContext* context, Call&& call);
  Previewer& previewer_;
  double max_call_s_;
  std::function<void(const std::string&)> on_store_error_;
};

}  // namespace textile::render
