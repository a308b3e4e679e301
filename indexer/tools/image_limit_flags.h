#pragma once

#include <CLI/CLI.hpp>

namespace textile::tools {

// The limits on untrusted images (io::ImageLimits; docs/operations.md, "Limits on untrusted
// images") for every program that reads sample or upload files, registered by this one
// function so that they have the same names and defaults everywhere:
//   --max-image-pixels N   pixels one image may declare (default 64 Mi)
//   --max-decoded-bytes N  bytes one sample's images may decode to together (default 2 GiB)
// Parsing them sets the process's limits (io::SetImageLimits), which every reader applies.
void AddImageLimitFlags(CLI::App& app);

}  // namespace textile::tools
