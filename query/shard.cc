#include "query/shard.h"

#include "indexer/index/content_hash.h"

namespace textile::query {

uint64_t IdHash(std::string_view id) {
  index::Fnv1a64 hash;
  hash.Update(id);
  return hash.digest();
}

}  // namespace textile::query
