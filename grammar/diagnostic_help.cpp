// The explanation table (diagnostic_help.h).
#include "grammar/diagnostic_help.h"

#include <array>

namespace ilmr {
namespace {

struct Row {
  DiagId id;
  DiagnosticHelp help;
};

constexpr Row kRows[] = {
#define HELP(id, meaning, fix) {DiagId::id, {meaning, fix}},
#include "grammar/diagnostic_help.def"
#undef HELP
};

// Index by id, built once.
const std::array<const DiagnosticHelp*, static_cast<size_t>(DiagId::kCount)>& Index() {
  static const auto index = [] {
    std::array<const DiagnosticHelp*, static_cast<size_t>(DiagId::kCount)> a{};
    for (const Row& r : kRows) a[static_cast<size_t>(r.id)] = &r.help;
    return a;
  }();
  return index;
}

bool Starts(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

}  // namespace

std::optional<DiagnosticHelp> HelpFor(DiagId id) {
  const size_t i = static_cast<size_t>(id);
  if (i >= Index().size() || Index()[i] == nullptr) return std::nullopt;
  return *Index()[i];
}

std::string_view PhaseOf(DiagId id) {
  const std::string_view n = Info(id).name;
  if (Starts(n, "Lex")) return "lexer";
  if (Starts(n, "Parse")) return "parser";
  if (Starts(n, "Check")) return "static checker";
  if (Starts(n, "Model")) return "robot model";
  if (Starts(n, "Image")) return "program image";
  if (Starts(n, "Run")) return "run time";
  if (Starts(n, "World")) return "world";
  if (Starts(n, "Ros")) return "ROS 2 robot bus";
  if (Starts(n, "Cli")) return "command line";
  return "toolchain";
}

}  // namespace ilmr
