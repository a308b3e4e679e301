#include "indexer/photometric/surface_from_path.h"

#include "indexer/io/diligent_format.h"
#include "indexer/io/surface_io.h"
#include "indexer/photometric/reconstruct.h"

namespace textile::photometric {
namespace fs = std::filesystem;

Surface SurfaceFromPath(const fs::path& path, const std::string& id,
                        const photometric::ReconstructOptions& options) {
  if (fs::is_directory(path) && fs::exists(path / "albedo.npy")) return io::ReadSurface(path, id);
  // A DiLiGenT directory, or a plain image: Reconstruct makes it an albedo-only surface.
  return photometric::Reconstruct(io::ReadPhotometricSample(path, id), options);
}

}  // namespace textile::photometric
