#include "query/service/api_convert.h"

#include "query/tables/table_layout.h"

namespace textile::query {

void ToApi(const proto::ReconstructionQuality& quality, v1::ReconstructionQuality* out) {
  out->set_condition_number(quality.condition_number());
  out->set_rms_residual(quality.rms_residual());
  out->set_shadow_fraction(quality.shadow_fraction());
  out->set_pixels(quality.pixels());
  out->set_method(quality.method());
  out->set_integration(quality.integration());
}

void ToApi(const proto::SampleMeta& meta, v1::Sample* out) {
  out->set_id(meta.id());
  out->set_class_name(meta.class_name());
  out->set_source_path(meta.source_path());
  out->set_content_hash(meta.content_hash());
  out->set_width(meta.width());
  out->set_height(meta.height());
  out->set_has_geometry(meta.has_geometry());
  out->set_lights(meta.lights_size());
  ToApi(meta.quality(), out->mutable_quality());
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

}  // namespace textile::query
