#pragma once

#include <filesystem>

#include "indexer/core/surface.h"

namespace textile::io {

// Writes a reconstructed surface as textile-reconstruct does (README, "textile-reconstruct"):
// normal.npy, albedo.npy, p.npy, q.npy, gradient.npy, height.npy, albedo.png, normalmap.png and
// maps.json (the scales that turn the 8-bit maps back into albedo and pixels of height).
// Files go to DIR/.partial first and are moved into DIR only when all are written, so an
// interrupted or failed run never leaves output that looks complete.
void WriteSurface(const Surface& surface, const std::filesystem::path& dir);

}  // namespace textile::io
