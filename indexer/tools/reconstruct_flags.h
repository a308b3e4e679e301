#pragma once

#include <CLI/CLI.hpp>

#include "indexer/photometric/reconstruct.h"

namespace textile::tools {

// The reconstruction flags of every program that reconstructs photometric samples
// (textile-reconstruct, textile-features, textile-index), registered by this one function so
// that they have the same names, checks, help and defaults everywhere:
//   --ps-method ls|robust   (default robust: 2.00 vs 4.17 deg on DiLiGenT ball, 6.32 vs 8.41 cat)
//   --integrator fc|dct     (default fc)
//   --max-condition X       (default 50, PsOptions)
//   --estimate-intensities  (off: ReconstructOptions::estimate_intensities)
// `--method` stays as a hidden alias of --ps-method: textile-reconstruct's earlier spelling, which
// users' scripts (textile-reconstruct --method ls|robust) may still use; nothing in this
// repository uses it.
inline constexpr photometric::PsMethod kDefaultPsMethod = photometric::PsMethod::kRobust;

// Sets *options to the defaults above and binds the flags to it (written when CLI11 parses).
void AddReconstructFlags(CLI::App& app, photometric::ReconstructOptions* options);

}  // namespace textile::tools
