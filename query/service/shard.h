#pragma once

#include <cstdint>
#include <string_view>

namespace textile::query {

// XXH3-64 (xxHash, as the store's content hashes) of a sample id: the shard split uses it, so it does not
// depend on how many processes serve.
uint64_t IdHash(std::string_view id);

// The MPI rank that holds a sample: IdHash(id) mod shards.
inline int ShardOf(std::string_view id, int shards) {
  return shards <= 1 ? 0 : int(IdHash(id) % uint64_t(shards));
}

}  // namespace textile::query
