#pragma once

#include <stdexcept>
#include <string>

namespace textile {

// An error in one sample's input: carries the sample's id and the cause, so a batch job can
// record it and go on. what() reads "sample 'ID': CAUSE".
class SampleError : public std::runtime_error {
 public:
  SampleError(std::string sample, std::string cause)
      : std::runtime_error("sample '" + sample + "': " + cause),
        sample_(std::move(sample)),
        cause_(std::move(cause)) {}

  const std::string& sample() const { return sample_; }
  const std::string& cause() const { return cause_; }

 private:
  std::string sample_;
  std::string cause_;
};

}  // namespace textile
