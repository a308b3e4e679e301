// A jobs column family record (JSON): store::JobState, which textile-index reads of the last job
// to tell an interrupted one. Never throws: a record it cannot read has no state.
#include "indexer/store/feature_store.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  textile::store::JobState(textile::fuzz::AsString(data, size));
  return 0;
}
