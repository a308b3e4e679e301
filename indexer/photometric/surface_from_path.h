#pragma once

#include <filesystem>
#include <string>

#include "indexer/io/diligent_format.h"
#include "indexer/core/surface.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::photometric {

// Reads one sample for textile-features; throws SampleError naming `id` on any bad input.
//  - A plain image file: an albedo-only surface (io::ReadPhotometricSample's images[0]).
//  - A surface directory holding albedo.npy (what textile-reconstruct writes): io::ReadSurface.
//  - A DiLiGenT photometric directory: textile::photometric::Reconstruct with `options`.
Surface SurfaceFromPath(const std::filesystem::path& path, const std::string& id,
                        const photometric::ReconstructOptions& options = {});

}  // namespace textile::photometric
