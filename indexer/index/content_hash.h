#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "indexer/io/diligent_format.h"

namespace textile::index {

// The content hash of a sample: XXH3-64 (Collet, xxHash; Debian's libxxhash) over its input
// files as the reader read them (io::ReadSampleFiles: each file's name, size and bytes, in the
// reader's order), then `options_fingerprint` (the reconstruction and feature options that change
// the output). Hashing the bytes the decoder then decodes reads each file once. Not
// cryptographic: it detects edits, not attacks. Returns "xxh3:" + 16 lowercase hex digits
// (store schema 2; schema 1 stored "fnv1a64:" digests).
std::string SampleContentHash(const io::SampleFiles& files, std::string_view options_fingerprint);

}  // namespace textile::index
