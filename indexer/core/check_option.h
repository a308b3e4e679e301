#pragma once

#include <sstream>
#include <stdexcept>
#include <string_view>

namespace textile {

// What an options struct's Check() uses (as COLMAP's CHECK_OPTION): throws std::invalid_argument
// "OPTIONS.FIELD = VALUE: must be RULE" when `ok` is false, so a bad value filled from a flag or
// by a caller is named before any work starts.
template <typename T>
void CheckOption(bool ok, std::string_view options, std::string_view field, const T& value,
                 std::string_view rule) {
  if (ok) return;
  std::ostringstream message;
  message << options << "." << field << " = " << value << ": must be " << rule;
  throw std::invalid_argument(message.str());
}

}  // namespace textile
