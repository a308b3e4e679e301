#pragma once

#include <cstdint>
#include <vector>

namespace textile::photometric {

// A solve may see only part of a sample's pixels: one rank's row slab in the slab-parallel
// reconstruction (distributed_reconstruct.h). What must be decided over the whole sample (robust
// mode's whole-image check, the no-pixel-solved refusal, the reported statistics) is combined
// through this interface, so every part takes the decision a serial solve of the whole takes.
// This base class is the serial case: this process holds the whole sample.
class SampleReduction {
 public:
  virtual ~SampleReduction() = default;

  // Element-wise sums over every part of the sample, in place.
  virtual void Sum(std::vector<double>* values) const;

  // For every list i, the value of 0-based rank k[i] (0 <= k[i] < its size summed over the parts)
  // in ascending order of values[i] pooled over every part. May reorder the lists.
  virtual std::vector<float> Select(std::vector<std::vector<float>>* values,
                                    const std::vector<int64_t>& k) const;
};

// The serial reduction (a shared instance: it has no state).
const SampleReduction& WholeSampleHere();

}  // namespace textile::photometric
