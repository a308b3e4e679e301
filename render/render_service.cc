#include "render/render_service.h"

#include <chrono>

#include "indexer/serving/call_deadline.h"
#include "indexer/store/feature_store.h"
#include "render/egl_context.h"

namespace textile::render {

template <typename Call>
grpc::Status RenderServiceImpl::Serve(grpc::ServerContext* context, Call&& call) {
  try {
    call(serving::CallDeadline(*context, max_call_s_), [context] { return context->IsCancelled(); });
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
