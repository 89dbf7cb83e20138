// The generated sections of the docs. A markdown file holds a section
// between `<!-- BEGIN GENERATED: name -->` and `<!-- END GENERATED: name -->`;
// everything between the two marker lines is what Generate(name) returns, so
// a test (and `ilmr-docs --check`) can tell when a table and its docs drift.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/result.h"

namespace ilmr::docs {

struct GeneratedSection {
  std::string_view name;  // as in the markers: "commands"
  std::string_view what;  // one line for --help
  std::string (*generate)();
};

// Every generated section: `commands` (ilmr::CommandReference,
// grammar/catalog_reference.h, from the command catalog),
// `parameters` (from the robot model's known parameters) and `fields` (from
// grammar/fields.def).
std::span<const GeneratedSection> Sections();
const GeneratedSection* FindSection(std::string_view name);

// The [PARAMETERS] table of docs/ROBOT_MODEL.md, from KnownParameters().
std::string ParameterReference();
// The variable fields table of docs/LANGUAGE.md, from grammar/fields.def.
std::string FieldReference();

std::string BeginMarker(std::string_view name);
std::string EndMarker(std::string_view name);
// The text between a section's marker lines (without them); an error when
// the markers are missing, doubled or out of order.
Result<std::string> ExtractSection(std::string_view text, std::string_view name);
// `text` with that section's body replaced by `body`.
Result<std::string> ReplaceSection(std::string_view text, std::string_view name,
                                   std::string_view body);
// The names of the sections `text` has markers for, in Sections() order.
std::vector<std::string_view> SectionsIn(std::string_view text);

// A short diff-like report of how `have` differs from `want`: the first
// differing hunk as `-` (have) and `+` (want) lines with line numbers,
// relative to `first_line` of the file. Empty when equal.
std::string DiffLines(std::string_view have, std::string_view want, size_t first_line = 1);

}  // namespace ilmr::docs
