#pragma once

#include <grpcpp/grpcpp.h>

#include "proto/textile/v1/render.grpc.pb.h"
#include "render/previewer.h"

namespace textile::render {

// textile.v1.RenderService over a Previewer. Status codes: INVALID_ARGUMENT (bad request),
// NOT_FOUND (unknown sample), UNAVAILABLE (no EGL display), RESOURCE_EXHAUSTED (queue full),
// DEADLINE_EXCEEDED or CANCELLED (abandoned render), DATA_LOSS (unreadable stored maps),
// INTERNAL (a renderer failure). Messages name the sample and the cause. A render is given up
// at the client's deadline, and at the latest max_call_s after it arrived (serving::CallDeadline).
class RenderServiceImpl final : public v1::RenderService::Service {
 public:
  explicit RenderServiceImpl(Previewer& previewer, double max_call_s = 0)
      : previewer_(previewer), max_call_s_(max_call_s) {}

  grpc::Status Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                      v1::RenderResponse* response) override;
  grpc::Status RenderSideBySide(grpc::ServerContext* context, const v1::SideBySideRequest* request,
                                v1::RenderResponse* response) override;

 private:
  template <typename Call>
  grpc::Status Serve(grpc::ServerContext* context, Call&& call);
  Previewer& previewer_;
  double max_call_s_;
};

}  // namespace textile::render
