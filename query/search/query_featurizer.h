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

  // A plain PNG or TIFF image: an albedo-only sample. A `zoom` other than 1 resamples the
  // image by it first (ResampleImage), as a camera that much nearer would see it.
  QueryVectors FromImage(const std::string& bytes, const std::string& id, double zoom = 1) const;
  // Images plus light directions (and optional intensities, mask): reconstructed, then every
  // data type. capture.ps_method / integrator override the defaults. A `zoom` other than 1
  // resamples every image and the mask by it before the reconstruction.
  QueryVectors FromCapture(const v1::PhotometricCapture& capture, const std::string& id,
                           double zoom = 1) const;

 private:
  QueryVectors Featurise(const std::filesystem::path& path, const std::string& id,
                         const photometric::ReconstructOptions& options) const;
  std::filesystem::path scratch_dir_;
  photometric::ReconstructOptions defaults_;
};

// PNG or TIFF bytes resampled to round(zoom * size) in the same format, depth and channels:
// anti-aliased area averaging when shrinking, bilinear when enlarging, nearest for a mask.
// Throws SampleError naming `id` when the bytes do not decode.
std::string ResampleImage(const std::string& bytes, double zoom, bool mask, const std::string& id);
// ".png" or ".tif" from the first bytes; empty when neither.
std::string ImageExtension(const std::string& bytes);

}  // namespace textile::query
