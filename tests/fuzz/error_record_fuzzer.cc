// An errors column family record (JSON): store::DecodeErrorRecord (FeatureStore::ListErrors,
// textile-store). Never throws: an unreadable value becomes the cause.
#include "indexer/store/feature_store.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string value = textile::fuzz::AsString(data, size);
  const auto e = textile::store::DecodeErrorRecord("sample/fuzz", value);
  if (e.key != "sample/fuzz") __builtin_trap();
  return 0;
}
