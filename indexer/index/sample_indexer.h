#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "indexer/core/photometric_sample.h"
#include "indexer/core/surface.h"
#include "indexer/io/catalogue.h"
#include "indexer/index/work_result.h"
#include "indexer/photometric/reconstruct.h"
#include "indexer/store/map_codec.h"
#include "indexer/store/sample_records.h"

namespace textile::index {

struct IndexOptions {
  photometric::ReconstructOptions reconstruct;
  store::MapEncoding map_encoding = store::MapEncoding::kRaw;  // docs/benchmarks.md
  // Also store the float maps and the mask, from which textile-store export rebuilds the files
  // textile-reconstruct writes (about 28 bytes per pixel; store/surface_records.h).
  bool float_maps = true;
  // Samples with more pixels are reconstructed by all ranks together (FFTW-MPI); 0: never.
  int64_t mpi_fft_threshold = 0;
  bool force = false;  // re-index even when the content hash is already stored
  // Benchmarking the write path (textile-index-bench's ceiling): each process reconstructs and
  // featurises the first sample it indexes, and stores every later one as a copy of those
  // records under its own id and content hash (files still read and hashed; nothing decoded).
  bool skip_compute = false;
  std::string job_id;
};

// The options that change what is stored, as text: part of every content hash.
std::string OptionsFingerprint(const IndexOptions& options);

// Read, hash, resume check, decode, reconstruct, featurise and encode one catalogue entry. Never
// throws for a bad sample: the result says which stage failed and why. `known_hashes` (id ->
// stored hash) makes an unchanged sample come back kSkipped; a sample above the MPI threshold comes
// back kDeferred. When the result is kIndexed, `records` holds the sample's records (the caller
// ships or writes them: result.records stays empty).
WorkResult IndexSample(const io::CatalogueEntry& entry, int64_t index, const IndexOptions& options,
                       const std::map<std::string, std::string>& known_hashes,
                       store::SampleRecords* records);

// Features, maps and metadata of a reconstructed surface as one sample's records (shared by the
// serial and the distributed path). Adds the features, maps and store stages to `times`.
store::SampleRecords BuildRecords(const io::CatalogueEntry& entry, const PhotometricSample& sample,
                                  const Surface& surface,
                                  const photometric::ReconstructReport& report,
                                  const std::string& content_hash, const IndexOptions& options,
                                  StageTimes* times);

}  // namespace textile::index
