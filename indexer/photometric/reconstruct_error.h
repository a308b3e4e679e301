#pragma once

#include <string>

#include "indexer/core/sample_error.h"

namespace textile::photometric {

// Why a sample could not be reconstructed. Callers act on this, never on the message text: the
// slab-parallel solve agrees on it across ranks, the index job files a failure under its stage.
enum class ReconstructFailure {
  kUnreadable,       // the sample's files could not be read (io::ReadPhotometricSample refused them)
  kBadInput,         // not a photometric capture: albedo-only, or fewer than 3 lights
  kIllConditioned,   // light directions near coplanar: condition number above the limit
  kNoSolvablePixel,  // no pixel of the whole sample has a solvable set of observations
};

// A SampleError (sample id + cause, so batch jobs record it and go on) with its typed failure.
class ReconstructError : public SampleError {
 public:
  ReconstructError(std::string sample, ReconstructFailure failure, std::string cause)
      : SampleError(std::move(sample), std::move(cause)), failure_(failure) {}

  ReconstructFailure failure() const { return failure_; }

 private:
  ReconstructFailure failure_;
};

}  // namespace textile::photometric
