#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "indexer/photometric/reconstruct.h"
#include "proto/textile/v1/query.pb.h"
#include "query/search/searcher.h"

namespace textile::query {

// Turns an uploaded query into feature vectors with the indexer's own code: the upload is
// written as the file or DiLiGenT directory it stands for (under a scratch directory, removed
// afterwards) and read by photometric::SurfaceFromPath and features::Featurise, exactly as
// textile-features and textile-index read a catalogue entry, so an uploaded image gives the
// vectors that indexing the same file stores. Bad input throws textile::SampleError naming `id`.
class QueryFeaturizer {
 public:
  QueryFeaturizer(std::filesystem::path scratch_dir, photometric::ReconstructOptions defaults);

  // A plain PNG or TIFF image: an albedo-only sample.
  QueryVectors FromImage(const std::string& bytes, const std::string& id) const;
  // Images plus light directions (and optional intensities, mask): reconstructed, then every
  // data type. capture.ps_method / integrator override the defaults.
  QueryVectors FromCapture(const v1::PhotometricCapture& capture, const std::string& id) const;

 private:
  QueryVectors Featurise(const std::filesystem::path& path, const std::string& id,
                         const photometric::ReconstructOptions& options) const;
  std::filesystem::path scratch_dir_;
  photometric::ReconstructOptions defaults_;
};

// ".png" or ".tif" from the first bytes; empty when neither.
std::string ImageExtension(const std::string& bytes);

}  // namespace textile::query
