// The fields of a variable, expanded from grammar/fields.def: the Field enum
// (by bytecode code), the rows in reading order with meaning and unit, and
// the lookups every layer uses (the parser and checker by spelling, the
// lowering by spelling to code, the disassembler and trace by code).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace ilmr {

inline constexpr size_t kFieldCount = 0
#define FIELD(name, spelling, code, meaning, unit) +1
#include "grammar/fields.def"
    ;

// By code; kCount is the number of fields (a variable's fields are an array
// of that size, indexed by code).
enum class Field : uint8_t {
#define FIELD(name, spelling, code, meaning, unit) name = code,
#include "grammar/fields.def"
  kCount = kFieldCount
};

struct FieldInfo {
  Field field;
  std::string_view name;  // the spelling: "status"
  std::string_view meaning;
  std::string_view unit;  // "m", "rad" or ""
};

// The rows of fields.def, in its (reading) order.
inline constexpr FieldInfo kFieldTable[] = {
#define FIELD(name, spelling, code, meaning, unit) {Field::name, spelling, meaning, unit},
#include "grammar/fields.def"
};

// The spellings in reading order (the grammar's `field` alternatives).
inline constexpr std::array<std::string_view, kFieldCount> kFieldNames = [] {
  std::array<std::string_view, kFieldCount> out{};
  for (size_t i = 0; i < kFieldCount; ++i) out[i] = kFieldTable[i].name;
  return out;
}();

// The codes are 0..kFieldCount-1, each once: a variable's fields are an
// array indexed by code.
static_assert([] {
  std::array<bool, kFieldCount> seen{};
  for (const FieldInfo& f : kFieldTable) {
    const auto code = static_cast<size_t>(f.field);
    if (code >= kFieldCount || seen[code]) return false;
    seen[code] = true;
  }
  return true;
}());

// The row of a field code, or nullptr when `code` is no field.
constexpr const FieldInfo* FieldRow(uint32_t code) {
  for (const FieldInfo& f : kFieldTable) {
    if (static_cast<uint32_t>(f.field) == code) return &f;
  }
  return nullptr;
}
// "status", "x", ...; "?" for a code that is no field.
constexpr std::string_view FieldName(Field f) {
  const FieldInfo* row = FieldRow(static_cast<uint32_t>(f));
  return row ? row->name : "?";
}
// The field spelled `name` (lowercase), or nullopt.
constexpr std::optional<Field> FieldByName(std::string_view name) {
  for (const FieldInfo& f : kFieldTable) {
    if (f.name == name) return f.field;
  }
  return std::nullopt;
}

}  // namespace ilmr
