// Names of an enum's values from one list. A small vocabulary (a severity,
// a block kind, a sensor) is one X-macro list of `X(Enumerator, "name")`
// rows, expanded once into the enum and once into its table of names, so
// an enumerator cannot be added without its name and the names are read
// both ways (value → name for messages and JSON, name → value for what
// users and clients send) from the same table:
//
//   #define ILMR_SEVERITIES(X) X(Note, "note") X(Warning, "warning") X(Error, "error")
//   enum class Severity : uint8_t { ILMR_SEVERITIES(ILMR_ENUMERATOR) };
//   inline constexpr std::string_view kSeverityNames[] = {ILMR_SEVERITIES(ILMR_ENUM_NAME)};
//
// Rows may carry more columns after the name; the two expanders ignore them.
// tests/lang/vocabulary_test.cpp checks every table and that no hand-written
// `switch` spells an enum's names a second time.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string_view>

#define ILMR_ENUMERATOR(e, name, ...) e,
#define ILMR_ENUM_NAME(e, name, ...) std::string_view{name},

namespace ilmr {

// The name of `v` in its table (in enum order), or "?" for a value outside it.
template <typename E>
constexpr std::string_view NameIn(std::span<const std::string_view> names, E v) {
  const auto i = static_cast<size_t>(v);
  return i < names.size() ? names[i] : std::string_view{"?"};
}

// The value named `name` (exactly), or nullopt.
template <typename E>
constexpr std::optional<E> ValueNamed(std::span<const std::string_view> names,
                                      std::string_view name) {
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

}  // namespace ilmr
