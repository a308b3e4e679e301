#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace textile {

// One spelling of an enum value.
template <typename Enum>
struct EnumName {
  Enum value;
  std::string_view name;
};

// The one source of truth for an enum's spellings (feature methods, data types, photometric
// methods, integrators, ...): parsing, printing, error messages, `--help` texts and the CLI11
// IsMember checks all read the same table, and so does anyone outside (the query service lists
// methods by name). `names` holds one canonical name per value, in display order; `aliases` are
// further spellings Parse accepts (never printed).
//
//   inline constexpr auto kIntegratorNames = MakeEnumNames<Integrator>(
//       "integrator", {{Integrator::kFrankotChellappa, "fc"}, {Integrator::kDctPoisson, "dct"}});
//   kIntegratorNames.Parse("dct");  kIntegratorNames.Name(Integrator::kDctPoisson);  // "dct"
//   app.add_option("--integrator", s)->check(CLI::IsMember(kIntegratorNames.Names()));
template <typename Enum, size_t N, size_t A = 0>
class EnumNames {
 public:
  constexpr EnumNames(std::string_view what, const std::array<EnumName<Enum>, N>& names,
                      const std::array<EnumName<Enum>, A>& aliases = {})
      : what_(what), names_(names), aliases_(aliases) {}

  // What the values are, for messages ("feature method").
  constexpr std::string_view what() const { return what_; }
  constexpr size_t size() const { return N; }
  constexpr const std::array<EnumName<Enum>, N>& entries() const { return names_; }

  // Every value, in table order (e.g. "all methods").
  constexpr std::array<Enum, N> Values() const {
    std::array<Enum, N> out{};
    for (size_t i = 0; i < N; ++i) out[i] = names_[i].value;
    return out;
  }

  // The canonical name; throws std::invalid_argument for a value the table lacks (a cast int).
  constexpr std::string_view Name(Enum value) const {
    for (const EnumName<Enum>& e : names_)
      if (e.value == value) return e.name;
    throw std::invalid_argument("no name for " + std::string(what_) + " value " +
                                std::to_string(static_cast<long long>(value)));
  }

  constexpr std::optional<Enum> TryParse(std::string_view text) const {
    for (const EnumName<Enum>& e : names_)
      if (e.name == text) return e.value;
    for (const EnumName<Enum>& e : aliases_)
      if (e.name == text) return e.value;
    return std::nullopt;
  }

  // Throws std::invalid_argument("unknown WHAT 'TEXT' (known: a, b, c)").
  Enum Parse(std::string_view text) const {
    if (const std::optional<Enum> v = TryParse(text)) return *v;
    throw std::invalid_argument("unknown " + std::string(what_) + " '" + std::string(text) +
                                "' (known: " + Joined() + ")");
  }

  // The canonical names in table order: CLI11's IsMember, help texts, service listings.
  std::vector<std::string> Names() const {
    std::vector<std::string> out;
    for (const EnumName<Enum>& e : names_) out.emplace_back(e.name);
    return out;
  }

  // "a, b, c" (or with another separator, e.g. " | " for a help text).
  std::string Joined(std::string_view separator = ", ") const {
    std::string out;
    for (const EnumName<Enum>& e : names_) {
      if (!out.empty()) out += separator;
      out += e.name;
    }
    return out;
  }

 private:
  std::string_view what_;
  std::array<EnumName<Enum>, N> names_;
  std::array<EnumName<Enum>, A> aliases_;
};

// Deduces the table sizes from braced lists:
//   MakeEnumNames<Weave>("weave", {{Weave::kPlain, "plain"}, ...}, {{Weave::kPlain, "tabby"}})
template <typename Enum, size_t N>
constexpr EnumNames<Enum, N> MakeEnumNames(std::string_view what,
                                           const EnumName<Enum> (&names)[N]) {
  return EnumNames<Enum, N>(what, std::to_array(names));
}
template <typename Enum, size_t N, size_t A>
constexpr EnumNames<Enum, N, A> MakeEnumNames(std::string_view what,
                                              const EnumName<Enum> (&names)[N],
                                              const EnumName<Enum> (&aliases)[A]) {
  return EnumNames<Enum, N, A>(what, std::to_array(names), std::to_array(aliases));
}

}  // namespace textile
