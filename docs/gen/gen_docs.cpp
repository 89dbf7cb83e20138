// ilmr-docs: prints, checks or rewrites the generated sections of the docs.
//   ilmr-docs [--section NAME]   print a section (default `commands`)
//   ilmr-docs --check FILE       exit 1 with a diff when FILE's generated
//                                sections differ from what would be generated
//   ilmr-docs --write FILE       rewrite FILE's generated sections in place
// Exit codes: 0 up to date / done, 1 out of date, 2 unreadable file or markers.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>

#include "docs/gen/docs_gen.h"
#include "grammar/result.h"

namespace {

using ilmr::docs::GeneratedSection;

// The 1-based line of the first byte after `name`'s begin marker.
size_t BodyLine(std::string_view text, std::string_view name) {
  size_t pos = text.find(ilmr::docs::BeginMarker(name));
  return static_cast<size_t>(std::count(text.begin(), text.begin() + pos, '\n')) + 2;
}

int Check(const std::string& path, std::string_view text) {
  auto names = ilmr::docs::SectionsIn(text);
  if (names.empty()) {
    fmt::print(stderr, "{}: no `<!-- BEGIN GENERATED: … -->` section\n", path);
    return 2;
  }
  int rc = 0;
  for (auto name : names) {
    auto have = ilmr::docs::ExtractSection(text, name);
    if (!have) {
      fmt::print(stderr, "{}: {}\n", path, have.error());
      return 2;
    }
    std::string want = ilmr::docs::FindSection(name)->generate();
    std::string diff = ilmr::docs::DiffLines(*have, want, BodyLine(text, name));
    if (diff.empty()) continue;
    fmt::print(stderr, "{}: generated section `{}` is out of date; run `ilmr-docs --write {}`\n{}",
               path, name, path, diff);
    rc = 1;
  }
  return rc;
}

int Write(const std::string& path, std::string text) {
  auto names = ilmr::docs::SectionsIn(text);
  if (names.empty()) {
    fmt::print(stderr, "{}: no `<!-- BEGIN GENERATED: … -->` section\n", path);
    return 2;
  }
  for (auto name : names) {
    auto next = ilmr::docs::ReplaceSection(text, name, ilmr::docs::FindSection(name)->generate());
    if (!next) {
      fmt::print(stderr, "{}: {}\n", path, next.error());
      return 2;
    }
    text = std::move(*next);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) {
    fmt::print(stderr, "{}: cannot write\n", path);
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ilmr-docs: the generated sections of the ILMR docs"};
  std::string section = "commands", check, write;
  std::string names;
  for (const auto& s : ilmr::docs::Sections()) names += fmt::format("\n  {}: {}", s.name, s.what);
  app.add_option("--section", section, "section to print" + names);
  app.add_option("--check", check, "exit 1 when FILE's generated sections are out of date");
  app.add_option("--write", write, "rewrite FILE's generated sections in place");
  CLI11_PARSE(app, argc, argv);
  if (!check.empty() || !write.empty()) {
    const std::string& path = check.empty() ? write : check;
    auto text = ilmr::ReadFile(path);
    if (!text) {
      fmt::print(stderr, "{}: cannot read: {}\n", path, text.error());
      return 2;
    }
    return check.empty() ? Write(path, std::move(*text)) : Check(path, *text);
  }
  const GeneratedSection* s = ilmr::docs::FindSection(section);
  if (!s) {
    fmt::print(stderr, "unknown section `{}`;{}\n", section, names);
    return 2;
  }
  fmt::print("{}", s->generate());
  return 0;
}
