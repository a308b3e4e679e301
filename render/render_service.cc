#include "render/render_service.h"

#include <chrono>

#include "indexer/store/feature_store.h"
#include "render/egl_context.h"

namespace textile::render {
namespace {

// The call's deadline on the steady clock (gRPC reports it on the system clock).
Clock::time_point Deadline(const grpc::ServerContext* context) {
  const auto deadline = context->deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return Clock::time_point::max();
  const auto left = deadline - std::chrono::system_clock::now();
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(left);
}

}  // namespace

template <typename Call>
grpc::Status RenderServiceImpl::Serve(grpc::ServerContext* context, Call&& call) {
  try {
    call(Deadline(context), [context] { return context->IsCancelled(); });
    return grpc::Status::OK;
  } catch (const InvalidRequest& e) {
    return {grpc::StatusCode::INVALID_ARGUMENT, e.what()};
  } catch (const SampleNotFound& e) {
    return {grpc::StatusCode::NOT_FOUND, e.what()};
  } catch (const EglUnavailable& e) {
    return {grpc::StatusCode::UNAVAILABLE, std::string("render worker has no OpenGL: ") + e.what()};
  } catch (const QueueFull& e) {
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, e.what()};
  } catch (const RenderAbandoned& e) {
    return {context->IsCancelled() ? grpc::StatusCode::CANCELLED : grpc::StatusCode::DEADLINE_EXCEEDED,
            e.what()};
  } catch (const MapsUnreadable& e) {
    return {grpc::StatusCode::DATA_LOSS, e.what()};
  } catch (const store::StoreError& e) {
    if (on_store_error_) on_store_error_(e.what());
    return {grpc::StatusCode::DATA_LOSS, e.what()};
  } catch (const std::exception& e) {
    return {grpc::StatusCode::INTERNAL, e.what()};
  }
}

grpc::Status RenderServiceImpl::Render(grpc::ServerContext* context, const v1::RenderRequest* request,
                                       v1::RenderResponse* response) {
  return Serve(context, [&](Clock::time_point deadline, const std::function<bool()>& cancelled) {
    *response = previewer_.Render(*request, deadline, cancelled);
  });
}

grpc::Status RenderServiceImpl::RenderSideBySide(grpc::ServerContext* context,
                                                 const v1::SideBySideRequest* request,
                                                 v1::RenderResponse* response) {
  return Serve(context, [&](Clock::time_point deadline, const std::function<bool()>& cancelled) {
    *response = previewer_.RenderSideBySide(*request, deadline, cancelled);
  });
}

}  // namespace textile::render
