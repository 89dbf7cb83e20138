// Generation of the TextMate grammar from the tables (textmate.h).
#include "tools/lsp/textmate.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "frontend/parser.h"
#include "grammar/command_catalog.h"
#include "tools/lsp/catalog_text.h"

namespace ilmr::lsp {
namespace {

using Json = nlohmann::ordered_json;

std::string Alternatives(std::vector<std::string> words) {
  // Longer first, so `endwhile` is not read as `end…`; `\b` guards the rest.
  std::sort(words.begin(), words.end(), [](const std::string& a, const std::string& b) {
    return a.size() != b.size() ? a.size() > b.size() : a < b;
  });
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : "|") + w;
  return out;
}

std::vector<std::string> CommandsOf(CommandCategory c) {
  std::vector<std::string> out;
  for (const CommandSpec& spec : Catalog()) {
    if (spec.category == c && !spec.statement && spec.id != CommandId::Break) {
      out.emplace_back(spec.name);
    }
  }
  return out;
}

}  // namespace

std::string TextMateGrammar() {
  std::vector<std::string> fields;
  for (auto f : VariableFields()) fields.emplace_back(f);
  Json patterns = Json::array();
  patterns.push_back({{"include", "#comment"}});
  patterns.push_back({{"include", "#skill-header"}});
  patterns.push_back({{"include", "#break"}});
  patterns.push_back({{"include", "#binding"}});
  patterns.push_back({{"include", "#keyword"}});
  patterns.push_back({{"include", "#command"}});
  patterns.push_back({{"include", "#argument"}});
  patterns.push_back({{"include", "#number"}});
  patterns.push_back({{"include", "#field"}});
  patterns.push_back({{"include", "#operator"}});
  patterns.push_back({{"include", "#punctuation"}});

  Json repo = Json::object();
  repo["comment"] = {{"name", "comment.line.double-slash.ilmr"}, {"match", "//.*$"}};
  repo["skill-header"] = {
      {"match", R"(^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:(\()([^()]*)(\)))?\s*(:)\s*(?=$|//))"},
      {"captures",
       {{"1", {{"name", "entity.name.function.skill.ilmr"}}},
        {"2", {{"name", "punctuation.section.parens.begin.ilmr"}}},
        {"3", {{"name", "variable.parameter.skill.ilmr"}}},
        {"4", {{"name", "punctuation.section.parens.end.ilmr"}}},
        {"5", {{"name", "punctuation.separator.skill.ilmr"}}}}}};
  repo["break"] = {{"match", R"((?i)\b(break)\b(?:\s*(\()(.*)(\)))?)"},
                   {"captures",
                    {{"1", {{"name", "keyword.control.break.ilmr"}}},
                     {"2", {{"name", "punctuation.section.parens.begin.ilmr"}}},
                     {"3", {{"name", "string.unquoted.break-text.ilmr"}}},
                     {"4", {{"name", "punctuation.section.parens.end.ilmr"}}}}}};
  // Not `priority = highest`: a reserved word is never a variable.
  repo["binding"] = {{"match", "^\\s*(?!(?i:" + Alternatives(ReservedWords()) +
                                   ")\\b)([A-Za-z_][A-Za-z0-9_]*)\\s*(=)(?!=)"},
                     {"captures",
                      {{"1", {{"name", "variable.other.assignment.ilmr"}}},
                       {"2", {{"name", "keyword.operator.assignment.ilmr"}}}}}};
  repo["keyword"] = {{"name", "keyword.control.ilmr"},
                     {"match", "(?i)\\b(" + Alternatives(ReservedWords()) + ")\\b"}};
  Json commands = Json::array();
  const std::pair<CommandCategory, const char*> kScopes[] = {
      {CommandCategory::Define, "support.function.define.ilmr"},
      {CommandCategory::Movement, "support.function.movement.ilmr"},
      {CommandCategory::Action, "support.function.action.ilmr"},
      {CommandCategory::Control, "keyword.control.command.ilmr"}};
  for (const auto& [cat, scope] : kScopes) {
    commands.push_back(
        {{"name", scope}, {"match", "(?i)\\b(" + Alternatives(CommandsOf(cat)) + ")\\b"}});
  }
  repo["command"] = {{"patterns", commands}};
  repo["argument"] = {
      {"patterns",
       Json::array({{{"match", R"((?<=[(,])\s*([A-Za-z_][A-Za-z0-9_]*)\s*(=)(?!=))"},
                     {"captures",
                      {{"1", {{"name", "variable.parameter.key.ilmr"}}},
                       {"2", {{"name", "keyword.operator.assignment.ilmr"}}}}}},
                    {{"match", "(?i)(?<=[(,])\\s*(" + Alternatives(ParameterWords()) +
                                   ")\\b(?=\\s*(?:[,)]|$))"},
                     {"captures", {{"1", {{"name", "constant.language.parameter.ilmr"}}}}}}})}};
  repo["number"] = {{"name", "constant.numeric.ilmr"},
                    {"match", R"((?<![\w.])(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)"}};
  repo["field"] = {
      {"match", "(?i)\\b([A-Za-z_][A-Za-z0-9_]*)(\\.)(" + Alternatives(fields) + ")\\b"},
      {"captures",
       {{"1", {{"name", "variable.other.ilmr"}}},
        {"2", {{"name", "punctuation.accessor.ilmr"}}},
        {"3", {{"name", "variable.other.property.ilmr"}}}}}};
  repo["operator"] = {
      {"patterns",
       Json::array({{{"name", "keyword.operator.comparison.ilmr"}, {"match", "==|!=|<=|>=|=>|<|>"}},
                    {{"name", "keyword.operator.assignment.ilmr"}, {"match", "="}},
                    {{"name", "keyword.operator.arithmetic.ilmr"}, {"match", "[-+*/]"}}})}};
  repo["punctuation"] = {
      {"patterns",
       Json::array({{{"name", "punctuation.section.parens.begin.ilmr"}, {"match", "\\("}},
                    {{"name", "punctuation.section.parens.end.ilmr"}, {"match", "\\)"}},
                    {{"name", "punctuation.separator.comma.ilmr"}, {"match", ","}}})}};

  Json g = {
      {"$schema", "https://raw.githubusercontent.com/martinring/tmlanguage/master/tmlanguage.json"},
      {"name", "ILMR"},
      {"scopeName", "source.ilmr"},
      {"fileTypes", {"ilmr"}},
      {"comment",
       "Generated by ilmr-tmgrammar from the command catalog, tokens.def and the parser's "
       "field list; do not edit (tests/lsp checks it)."},
      {"patterns", patterns},
      {"repository", repo}};
  return g.dump(2) + "\n";
}

}  // namespace ilmr::lsp
