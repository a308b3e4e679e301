#include "query/service/sample_listing.h"

#include <exception>
#include <string>

#include "query/service/api_convert.h"
#include "query/service/serving_catalogue.h"

namespace textile::query {

grpc::Status AnswerListSamples(const SearchEngine& engine, const v1::ListSamplesRequest& request,
                               v1::ListSamplesResponse* response) {
  if (request.offset() < 0)
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "offset " + std::to_string(request.offset()) + " is negative");
  if (request.limit() < 0 || request.limit() > kMaxListLimit)
    return grpc::Status(grpc::StatusCode::INVALID_ARGUMENT,
                        "limit " + std::to_string(request.limit()) + " is outside 0.." +
                            std::to_string(kMaxListLimit));
  const int64_t begin = request.offset();
  const int64_t end = begin + (request.limit() == 0 ? kDefaultListLimit : request.limit());
  int64_t index = 0;
  try {
    engine.ForEachSample([&](const proto::SampleMeta& meta) {
      if (index >= begin && index < end) {
        ToApi(meta, response->add_samples());
        response->mutable_samples()->rbegin()->clear_tables();
      }
      ++index;
    });
  } catch (const std::exception& e) {
    return grpc::Status(grpc::StatusCode::UNAVAILABLE, e.what());
  }
  response->set_total(index);
  return grpc::Status::OK;
}

}  // namespace textile::query
