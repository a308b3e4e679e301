#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "indexer/core/surface.h"

namespace textile::io {

// A surface directory (docs/formats.md, "Surface directories"): the float maps as .npy (normal,
// albedo, p, q, gradient, height), the 8-bit maps albedo.png and normalmap.png (store::GpuMaps,
// RGBA8), mask.png (8-bit grey, 255 inside) and maps.json (the scales that turn the 8-bit maps back
// into albedo and pixels of height). The one reader and writer of this layout: textile-reconstruct,
// textile-features and textile-store export use it.
inline constexpr std::array<std::string_view, 10> kSurfaceFiles = {
    "albedo.npy", "normal.npy", "p.npy",         "q.npy",    "gradient.npy",
    "height.npy", "albedo.png", "normalmap.png", "mask.png", "maps.json"};

// Writes `surface` (albedo-only: albedo.npy, albedo.png, normalmap.png, mask.png, maps.json) as
// DIR. The files are written into a sibling staging directory (.NAME.partial-XXXXXX) that then
// becomes DIR in one rename (an existing DIR is swapped out atomically with renameat2's
// RENAME_EXCHANGE where the filesystem has it, and removed), so DIR is only ever absent, the old
// whole or the new whole. An existing DIR holding anything but kSurfaceFiles is refused
// (std::runtime_error), never replaced. Throws std::invalid_argument naming the surface when a
// map it needs is missing or of the wrong size or type.
void WriteSurface(const Surface& surface, const std::filesystem::path& dir);

// Reads a surface directory. albedo.npy is required (H x W x 3); mask.png is optional (all inside
// when absent); with normal.npy (H x W x 3) the surface has geometry: p.npy, q.npy, gradient.npy
// are read when present and otherwise derived by NormalsToGradients; height.npy is read when
// present and left empty otherwise (integration is photometric's). Throws SampleError naming
// `id` and the file on anything missing, unreadable or of the wrong shape.
Surface ReadSurface(const std::filesystem::path& dir, const std::string& id);

}  // namespace textile::io
