// Bad input never crashes, hangs or overflows the stack: random bytes,
// every truncation of every valid example, random mutations, and the
// pathological shapes (10,000-deep `if` nesting, 10,000 `(`). Each case also
// checks that the tree's ranges lie inside the file, and that input known to
// be broken got a diagnostic. Fixed seeds and bounded iterations keep the
// default run to a few seconds (ILMR_LONG_TESTS=1 for a long run).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <regex>

#include "frontend/ast_dump.h"
#include "grammar/limits.h"
#include "parse_helpers.h"

namespace ilmr {
namespace {

using test::IlmrFiles;
using test::ParseText;
using test::ReadText;
using test::SourceDir;

class RangeChecker {
 public:
  RangeChecker(FileId file, size_t size) : file_(file), size_(size) {}

  void Check(const Ast& ast) {
    Level(ast.main);
    for (const auto& s : ast.skills) {
      In(s.name_range);
      for (const auto& p : s.params) In(p.range);
      Level(s.body);
    }
  }

 private:
  void In(SourceRange r) {
    ASSERT_EQ(r.file, file_);
    ASSERT_LE(r.begin, r.end);
    ASSERT_LE(r.end, size_);
  }
  void Level(const ilmr::Level& level) {
    for (const auto& b : level.blocks) {
      ASSERT_FALSE(b.stmts.empty());
      In(b.range);
      for (const auto& s : b.stmts) Stmt(s);
    }
  }
  void Stmt(const ilmr::Stmt& s) {
    In(s.range);
    for (const auto& a : s.args) {
      In(a.range);
      if (a.value) Expr(*a.value);
    }
    if (s.expr) Expr(*s.expr);
    if (s.body) Level(*s.body);
    if ((s.kind == StmtKind::If || s.kind == StmtKind::While) && !s.expr) FAIL() << "no condition";
  }
  void Expr(const ilmr::Expr& e) {
    In(e.range);
    if (e.lhs) Expr(*e.lhs);
    if (e.rhs) Expr(*e.rhs);
  }

  FileId file_;
  size_t size_;
};

// Parses `text`, checks the tree, dumps it; returns the parse.
std::unique_ptr<test::Parsed> Survive(const std::string& text) {
  auto p = ParseText(text);
  RangeChecker(p->file, text.size()).Check(p->ast);
  EXPECT_FALSE(DumpAst(p->sm, p->ast).empty());
  for (const auto& d : p->diags.All()) {
    EXPECT_LE(d.range.end, text.size());
    if (d.id != DiagId::CliMoreDiagnostics) {
      EXPECT_EQ(d.severity, Severity::Error);
    }
  }
  return p;
}

// Open blocks at the end of `text`, by a line scan independent of the parser:
// the first word of each line (after an optional `name =`), comments cut.
int OpenBlocks(const std::string& text) {
  static const std::regex first_word(R"(^\s*(?:[A-Za-z][A-Za-z0-9_]*\s*=\s*)?([A-Za-z]+))");
  int depth = 0;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) {
    line = line.substr(0, line.find("//"));
    std::smatch m;
    if (!std::regex_search(line, m, first_word)) continue;
    std::string w = m[1].str();
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    // A word only counts when it is whole: `iffy` is no `if`.
    size_t after = static_cast<size_t>(m.position(1) + m.length(1));
    if (after < line.size() &&
        (std::isalnum(static_cast<unsigned char>(line[after])) || line[after] == '_'))
      continue;
    if (w == "if" || w == "while" || w == "check") ++depth;
    if (w == "endif" || w == "endwhile" || w == "checkend") --depth;
  }
  return depth;
}

// ILMR_LONG_TESTS=1 multiplies the random iterations by 100 (minutes, not
// seconds); the default run stays short.
int Iterations(int n) {
  return std::getenv("ILMR_LONG_TESTS") ? n * 100 : n;
}

std::vector<std::string> ValidExamples() {
  std::vector<std::string> out;
  for (const auto& f : IlmrFiles(SourceDir() / "grammar/examples/valid"))
    out.push_back(ReadText(f));
  return out;
}

TEST(Robustness, RandomBytes) {
  std::mt19937 rng(20031);
  for (int i = 0; i < Iterations(300); ++i) {
    std::string text(rng() % 2000 + 50, '\0');
    for (char& c : text) c = static_cast<char>(rng() & 0xff);
    auto p = Survive(text);
    EXPECT_TRUE(p->diags.HasErrors()) << "random input " << i << " parsed cleanly";
  }
}

TEST(Robustness, RandomTokenSoup) {
  const char* pieces[] = {"if",       "(",      ")",        "endif",   "while", "endwhile", "check",
                          "checkend", "\n",     "\n\n",     "=",       "x",     "turn",     "3.5",
                          ",",        "break(", "d=",       "<",       "=>",    "-",        "*",
                          ".",        ":",      "priority", "highest", "// c",  "skill:",   " "};
  std::mt19937 rng(5);
  for (int i = 0; i < Iterations(400); ++i) {
    std::string text;
    size_t n = rng() % 200;
    for (size_t k = 0; k < n; ++k) text += pieces[rng() % std::size(pieces)];
    auto p = Survive(text);
    if (OpenBlocks(text) > 0) {
      EXPECT_TRUE(p->diags.HasErrors()) << text;
    }
  }
}

TEST(Robustness, EveryTruncationOfEveryValidExample) {
  for (const auto& full : ValidExamples()) {
    for (size_t cut = 0; cut <= full.size(); ++cut) {
      std::string text = full.substr(0, cut);
      auto p = Survive(text);
      if (OpenBlocks(text) > 0) {
        ASSERT_TRUE(p->diags.HasErrors()) << "unclosed block not reported in:\n" << text;
      }
    }
  }
}

TEST(Robustness, RandomMutationsOfValidExamples) {
  auto examples = ValidExamples();
  std::mt19937 rng(77);
  const std::string inserts[] = {
      std::string(1, '\0'), "(", ")", "\n",   "\nendif\n", "if(",
      "while(a)\n",         "=", "#", "\xff", "..",        std::string(5000, 'x')};
  for (int i = 0; i < Iterations(1500); ++i) {
    std::string text = examples[rng() % examples.size()];
    int edits = 1 + static_cast<int>(rng() % 4);
    bool nul = false;
    for (int e = 0; e < edits && !text.empty(); ++e) {
      size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: {
          const std::string& ins = inserts[rng() % std::size(inserts)];
          nul = nul || ins == std::string(1, '\0');
          text.insert(at, ins);
          break;
        }
        case 1:
          text.erase(at, rng() % 20);
          break;
        default:
          text[at] = static_cast<char>(rng() & 0xff);
          break;
      }
    }
    auto p = Survive(text);
    if (nul && text.find('\0') != std::string::npos) {
      EXPECT_TRUE(p->diags.HasErrors());
    }
  }
}

// Debug and sanitizer builds run several times slower.
#ifdef NDEBUG
constexpr double kSlowBuild = 1;
#else
constexpr double kSlowBuild = 10;
#endif

template <typename F>
void WithinSeconds(double limit, F&& f) {
  limit *= kSlowBuild;
  auto start = std::chrono::steady_clock::now();
  f();
  std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  EXPECT_LT(took.count(), limit);
}

int Count(const test::Parsed& p, DiagId id) {
  int n = 0;
  for (const auto& d : p.diags.All()) n += d.id == id;
  return n;
}

TEST(Robustness, TenThousandDeepIfNesting) {
  WithinSeconds(2, [] {
    std::string open, close;
    for (int i = 0; i < 10000; ++i) open += "if(a)\n";
    for (int i = 0; i < 10000; ++i) close += "endif\n";
    auto closed = Survive(open + "goahead(1)\n" + close + "stop\n");
    EXPECT_EQ(closed->Ids(), std::vector<std::string>{"ParseNestingTooDeep@65"});
    EXPECT_EQ(closed->ast.main.blocks.at(0).stmts.back().callee, "stop");
    auto unclosed = Survive(open);
    EXPECT_EQ(Count(*unclosed, DiagId::ParseNestingTooDeep), 1);
    EXPECT_EQ(Count(*unclosed, DiagId::ParseExpectedEndif), limits::kMaxNesting);
  });
}

TEST(Robustness, TenThousandDeepMixedNesting) {
  WithinSeconds(2, [] {
    std::string text;
    for (int i = 0; i < 10000; ++i)
      text += i % 3 == 0 ? "w = while(a)\n" : i % 3 == 1 ? "if(b)\n" : "check\n";
    auto p = Survive(text + "x\n");
    EXPECT_EQ(Count(*p, DiagId::ParseNestingTooDeep), 1);
  });
}

TEST(Robustness, TenThousandOpenParens) {
  WithinSeconds(2, [] {
    auto long_line = Survive("x = " + std::string(10000, '(') + "1\n");
    EXPECT_EQ(long_line->Ids(), std::vector<std::string>{"LexLineTooLong@1"});
    auto deep = Survive("x = " + std::string(4000, '(') + "1\n");
    EXPECT_EQ(deep->Ids(), std::vector<std::string>{"ParseNestingTooDeep@1"});
    auto minus = Survive("x = " + std::string(4000, '-') + "1\n");
    EXPECT_EQ(minus->Ids(), std::vector<std::string>{"ParseNestingTooDeep@1"});
    std::string ifs;
    for (int i = 0; i < 1000; ++i) ifs += "if(";
    EXPECT_TRUE(Survive(ifs + "\n")->diags.HasErrors());
  });
}

TEST(Robustness, LongFlatInputs) {
  WithinSeconds(3, [] {
    std::string lines;
    for (int i = 0; i < 20000; ++i) lines += i % 7 == 0 ? "\n" : "t = turn(d=90,c=0.2) // c\n";
    auto p = Survive(lines);
    EXPECT_TRUE(p->diags.All().empty());
    std::string sum = "x = 1";
    while (sum.size() + 4 < limits::kMaxLineBytes) sum += " + 1";
    EXPECT_TRUE(Survive(sum + "\n")->diags.All().empty());
    std::string strays;
    for (int i = 0; i < 10000; ++i) strays += "endwhile\n";
    // Every one is counted; the first kMaxDiagnostics are kept.
    auto many = Survive(strays);
    EXPECT_EQ(many->diags.ErrorCount(), 10000u);
    EXPECT_EQ(Count(*many, DiagId::ParseUnmatchedClose), static_cast<int>(limits::kMaxDiagnostics));
  });
}

}  // namespace
}  // namespace ilmr
