#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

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

// The fields of a list ("0, 30,60" -> "0", "30", "60"): split at `separator`, spaces and tabs
// trimmed, blank fields dropped. Each field is then parsed whole by the functions above.
inline std::vector<std::string> SplitFields(std::string_view text, char separator) {
  std::vector<std::string> fields;
  while (!text.empty()) {
    const size_t end = std::min(text.find(separator), text.size());
    const std::string_view field = text.substr(0, end);
    const size_t first = field.find_first_not_of(" \t");
    if (first != std::string_view::npos)
      fields.emplace_back(field.substr(first, field.find_last_not_of(" \t") - first + 1));
    text.remove_prefix(std::min(end + 1, text.size()));
  }
  return fields;
}

}  // namespace textile
