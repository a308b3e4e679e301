#include "query/service/shard.h"

#include <xxhash.h>

namespace textile::query {

uint64_t IdHash(std::string_view id) {
  return XXH3_64bits(id.data(), id.size());
}

}  // namespace textile::query
