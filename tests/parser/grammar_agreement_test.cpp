// grammar/ilmr.ebnf against its implementations: the rules quoted above the
// parse functions of frontend/parser.cpp are exactly the grammar's SYNTAX
// rules, word for word; the lexer quotes exactly its LEXICAL rules; and the
// COMMAND ARGUMENTS part has one `<command>_args` rule per catalog command
// naming every keyword the catalog accepts; the `field` rule lists the
// fields of grammar/fields.def in its order.
#include <gtest/gtest.h>

#include <cctype>
#include <map>
#include <regex>
#include <set>

#include "grammar/command_catalog.h"
#include "grammar/fields.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

using test::ReadText;
using test::SourceDir;

// Collapses runs of white space to one space and trims.
std::string Squash(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string StripComments(std::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text.substr(i, 2) == "(*") {
      size_t end = text.find("*)", i + 2);
      if (end == std::string_view::npos) break;
      i = end + 1;
      continue;
    }
    out += text[i];
  }
  return out;
}

// name -> definition (squashed, without the `;`) of every rule in `text`.
std::map<std::string, std::string> Rules(std::string_view section) {
  std::map<std::string, std::string> rules;
  std::string text = StripComments(section);
  std::string current;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '?') {
      quote = c;
    } else if (c == ';') {
      size_t eq = current.find('=');
      EXPECT_NE(eq, std::string::npos) << "not a rule: " << current;
      if (eq != std::string::npos) {
        std::string name = Squash(current.substr(0, eq));
        EXPECT_EQ(rules.count(name), 0u) << "rule defined twice: " << name;
        rules[name] = Squash(current.substr(eq + 1));
      }
      current.clear();
      continue;
    }
    current += c;
  }
  EXPECT_EQ(Squash(current), "") << "text after the last rule";
  return rules;
}

struct Grammar {
  std::map<std::string, std::string> syntax, lexical, commands;
};

Grammar LoadGrammar() {
  std::string text = ReadText(SourceDir() / "grammar/ilmr.ebnf");
  size_t syntax = text.find("1. SYNTAX  ");
  size_t lexical = text.find("2. LEXICAL  ");
  size_t commands = text.find("3. COMMAND ARGUMENTS (");
  EXPECT_TRUE(syntax != std::string::npos && lexical != std::string::npos &&
              commands != std::string::npos);
  // Each marker sits inside a banner comment; a section starts at the line
  // after its marker's.
  auto from = [&](size_t marker) { return text.find('\n', marker) + 1; };
  auto cut = [&](size_t a, size_t b) { return std::string_view(text).substr(a, b - a); };
  Grammar g;
  g.syntax = Rules(cut(from(syntax), text.rfind("(* ===", lexical)));
  g.lexical = Rules(cut(from(lexical), text.rfind("(* ===", commands)));
  g.commands = Rules(std::string_view(text).substr(from(commands)));
  return g;
}

struct Quote {
  std::string name, definition, next_code_line;
};

// `// rule = definition ;` comment lines and the first code line after each.
std::vector<Quote> Quotes(const std::string& source) {
  static const std::regex re(R"(^\s*// ([a-z_]+) = (.*)$)");
  std::vector<Quote> out;
  std::vector<std::string> lines;
  std::stringstream ss(source);
  for (std::string line; std::getline(ss, line);) lines.push_back(line);
  for (size_t i = 0; i < lines.size(); ++i) {
    std::smatch m;
    if (!std::regex_match(lines[i], m, re)) continue;
    Quote q{m[1].str(), m[2].str(), {}};
    for (size_t j = i + 1; j < lines.size(); ++j) {
      if (Squash(lines[j]).rfind("//", 0) != 0) {
        q.next_code_line = lines[j];
        break;
      }
    }
    out.push_back(q);
  }
  return out;
}

TEST(GrammarAgreement, GrammarHasAllThreeParts) {
  Grammar g = LoadGrammar();
  EXPECT_GE(g.syntax.size(), 20u);
  EXPECT_GE(g.lexical.size(), 8u);
  EXPECT_GE(g.commands.size(), 33u);
  EXPECT_TRUE(g.syntax.count("file"));
  EXPECT_TRUE(g.lexical.count("number"));
}

TEST(GrammarAgreement, ParserQuotesExactlyTheSyntaxRules) {
  Grammar g = LoadGrammar();
  std::set<std::string> quoted;
  for (const auto& q : Quotes(ReadText(SourceDir() / "frontend/parser.cpp"))) {
    quoted.insert(q.name);
    auto it = g.syntax.find(q.name);
    if (it == g.syntax.end()) {
      ADD_FAILURE() << "parser.cpp quotes `" << q.name << "`, which is no SYNTAX rule of ilmr.ebnf";
      continue;
    }
    EXPECT_EQ(Squash(q.definition), it->second + " ;") << "parser.cpp's quote of " << q.name;
    EXPECT_NE(q.next_code_line.find("Parser::Parse"), std::string::npos)
        << "the quote of " << q.name << " does not open a parse function: " << q.next_code_line;
  }
  for (const auto& [name, def] : g.syntax) {
    EXPECT_TRUE(quoted.count(name)) << "no parse function quotes `" << name << " = " << def << "`";
  }
}

TEST(GrammarAgreement, LexerQuotesExactlyTheLexicalRules) {
  Grammar g = LoadGrammar();
  std::set<std::string> quoted;
  for (const auto& q : Quotes(ReadText(SourceDir() / "frontend/lexer.cpp"))) {
    quoted.insert(q.name);
    EXPECT_TRUE(g.lexical.count(q.name)) << "lexer.cpp quotes `" << q.name << "`, no LEXICAL rule";
  }
  for (const auto& [name, def] : g.lexical) {
    EXPECT_TRUE(quoted.count(name)) << "lexer.cpp does not quote `" << name << "`";
  }
}

// The quoted words ("left") of a definition.
std::set<std::string> Terminals(const std::string& def) {
  std::set<std::string> out;
  static const std::regex re("\"([A-Za-z_]+)\"");
  for (std::sregex_iterator it(def.begin(), def.end(), re), end; it != end; ++it) {
    out.insert((*it)[1].str());
  }
  return out;
}

std::set<std::string> Choices(const CommandSpec& c) {
  std::set<std::string> out;
  for (const auto& form : c.forms) {
    for (const auto& p : form.params) {
      std::string_view rest = p.choices;
      while (!rest.empty()) {
        size_t bar = rest.find('|');
        out.insert(std::string(rest.substr(0, bar)));
        if (bar == std::string_view::npos) break;
        rest.remove_prefix(bar + 1);
      }
      if (!p.key.empty()) out.insert(std::string(p.key));
    }
  }
  return out;
}

TEST(GrammarAgreement, OneArgsRulePerCatalogCommand) {
  Grammar g = LoadGrammar();
  std::set<std::string> names;
  for (const auto& c : Catalog()) {
    std::string rule = std::string(c.name) + "_args";
    names.insert(rule);
    if (c.id == CommandId::Break) {
      EXPECT_TRUE(g.syntax.count(rule)) << "break's arguments are the syntactic break_args";
      continue;
    }
    auto it = g.commands.find(rule);
    if (it == g.commands.end()) {
      ADD_FAILURE() << "ilmr.ebnf has no " << rule;
      continue;
    }
    std::set<std::string> choices = Choices(c);
    std::set<std::string> terminals = Terminals(it->second);
    for (const auto& w : choices) {
      EXPECT_TRUE(terminals.count(w)) << rule << " does not name the catalog's `" << w << "`";
    }
    for (const auto& w : terminals) {
      EXPECT_TRUE(choices.count(w)) << rule << " names `" << w << "`, unknown to the catalog";
    }
  }
  for (const auto& [name, def] : g.commands) {
    if (name.size() > 5 && name.substr(name.size() - 5) == "_args") {
      EXPECT_TRUE(names.count(name)) << name << " is no catalog command";
    }
  }
}

// The grammar's `field` rule is the field table's spellings, in its order;
// a field spelled anywhere else (the lowering, disassembler, trace, parser
// message) comes from the same table, so this is the one place they meet.
TEST(GrammarAgreement, FieldRuleIsTheFieldTable) {
  Grammar g = LoadGrammar();
  ASSERT_TRUE(g.syntax.count("field"));
  std::string expected;
  for (std::string_view f : kFieldNames) {
    if (!expected.empty()) expected += " | ";
    expected += "\"" + std::string(f) + "\"";
  }
  EXPECT_EQ(g.syntax["field"], expected);
}

// Every field's name, meaning and code round-trip through the lookups that
// the parser, lowering, disassembler and trace use.
TEST(GrammarAgreement, FieldLookupsReadTheTable) {
  EXPECT_EQ(size_t(Field::kCount), std::size(kFieldTable));
  for (const FieldInfo& f : kFieldTable) {
    EXPECT_EQ(FieldByName(f.name), f.field) << f.name;
    EXPECT_EQ(FieldName(f.field), f.name);
    EXPECT_FALSE(f.meaning.empty()) << f.name;
  }
  EXPECT_FALSE(FieldByName("speed").has_value());
  EXPECT_EQ(FieldRow(uint32_t(Field::kCount)), nullptr);
  // The bytecode codes are part of the image format.
  EXPECT_EQ(uint32_t(Field::Status), 0u);
  EXPECT_EQ(uint32_t(Field::Value), 4u);
  EXPECT_EQ(uint32_t(Field::Ok), 6u);
}

// No second list of the field spellings in the sources that used to keep
// their own (fields.def is the one).
TEST(GrammarAgreement, NoSecondFieldList) {
  const std::regex list(R"re("status",\s*"(x|ok)")re");
  for (const char* file :
       {"frontend/parser.cpp", "frontend/checker.cpp", "bytecode/lower.cpp", "bytecode/disasm.cpp",
        "vm/trace.cpp", "bytecode/program.h", "tools/lsp/assist.cpp", "tools/lsp/textmate.cpp"}) {
    EXPECT_FALSE(std::regex_search(ReadText(SourceDir() / file), list)) << file;
  }
}

}  // namespace
}  // namespace ilmr
