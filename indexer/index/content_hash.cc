#include "indexer/index/content_hash.h"

#include <cstdio>
#include <memory>
#include <stdexcept>

#include <xxhash.h>

namespace textile::index {

std::string SampleContentHash(const io::SampleFiles& files, std::string_view options_fingerprint) {
  const std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> state(XXH3_createState(),
                                                                               XXH3_freeState);
  if (!state || XXH3_64bits_reset(state.get()) != XXH_OK)
    throw std::runtime_error("XXH3: cannot allocate a hash state");
  for (const io::SampleFile& file : files.files) {
    const uint64_t size = file.bytes.size();
    XXH3_64bits_update(state.get(), file.name.data(), file.name.size());
    XXH3_64bits_update(state.get(), &size, sizeof(size));
    XXH3_64bits_update(state.get(), file.bytes.data(), file.bytes.size());
  }
  XXH3_64bits_update(state.get(), options_fingerprint.data(), options_fingerprint.size());
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(XXH3_64bits_digest(state.get())));
  return std::string("xxh3:") + hex;
}

}  // namespace textile::index
