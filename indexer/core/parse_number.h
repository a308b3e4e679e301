#pragma once

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace textile {

// `text` without surrounding spaces and a leading '+' (std::from_chars takes neither).
inline std::string_view TrimNumber(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  if (text.size() > 1 && text.front() == '+') text.remove_prefix(1);
  return text;
}

// The whole of `text` as a finite number, or nothing ("1.5x", "", "nan" and "inf" are nothing).
inline std::optional<double> ParseFiniteDouble(std::string_view text) {
  text = TrimNumber(text);
  double v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

// The whole of `text` as an int, or nothing.
inline std::optional<int> ParseInt(std::string_view text) {
  text = TrimNumber(text);
  int v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

}  // namespace textile
