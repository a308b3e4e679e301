#include "query/sample_listing.h"

#include <exception>
#include <string>

#include "query/serving_catalogue.h"

namespace textile::query {

void FillSample(const proto::SampleMeta& meta, v1::Sample* out) {
  out->set_id(meta.id());
  out->set_class_name(meta.class_name());
  out->set_source_path(meta.source_path());
  out->set_content_hash(meta.content_hash());
  out->set_width(meta.width());
  out->set_height(meta.height());
  out->set_has_geometry(meta.has_geometry());
  out->set_lights(meta.lights_size());
  const auto& q = meta.quality();
  auto* quality = out->mutable_quality();
  quality->set_condition_number(q.condition_number());
  quality->set_rms_residual(q.rms_residual());
  quality->set_shadow_fraction(q.shadow_fraction());
  quality->set_pixels(q.pixels());
  quality->set_method(q.method());
  quality->set_integration(q.integration());
  out->set_indexed_unix_ms(meta.indexed_unix_ms());
  out->set_job_id(meta.job_id());
  for (const std::string& key : meta.feature_keys()) {
    TableKey table_key;
    if (!TableOfFeatureKey(key, &table_key)) continue;
    auto* table = out->add_tables();
    table->set_method(table_key.method);
    table->set_data(table_key.data);
  }
}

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
        FillSample(meta, response->add_samples());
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
