// The diagnostic registry's table, the engine that collects diagnostics, and
// their text and JSON forms.
#include "grammar/diagnostics.h"

#include <algorithm>
#include <array>
#include <cctype>

#include "grammar/limits.h"

namespace ilmr {
namespace {

constexpr std::array<DiagInfo, static_cast<size_t>(DiagId::kCount)> kDiagTable = {{
#define DIAG(id, sev, tmpl) {#id, Severity::sev, tmpl},
#include "grammar/diagnostics.def"
}};

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string Location(const SourceManager& sm, SourceRange r) {
  if (!r.Valid()) return "ilmr";
  LineCol lc = sm.Begin(r);
  return fmt::format("{}:{}:{}", sm.File(r.file).Name(), lc.line, lc.col);
}

std::string JsonRange(const SourceManager& sm, SourceRange r) {
  if (!r.Valid()) return "null";
  LineCol b = sm.Begin(r), e = sm.End(r);
  return fmt::format(R"({{"start":{{"line":{},"col":{}}},"end":{{"line":{},"col":{}}}}})", b.line,
                     b.col, e.line, e.col);
}

}  // namespace

namespace {
std::string MoreMessage(size_t dropped) {
  return fmt::format(fmt::runtime(Info(DiagId::CliMoreDiagnostics).tmpl), dropped,
                     dropped == 1 ? "" : "s", limits::kMaxDiagnostics);
}
}  // namespace

const DiagInfo& Info(DiagId id) {
  return kDiagTable.at(static_cast<size_t>(id));
}

std::string_view SeverityName(Severity s) {
  switch (s) {
    case Severity::Note:
      return "note";
    case Severity::Warning:
      return "warning";
    case Severity::Error:
      return "error";
  }
  return "error";
}

std::optional<DiagId> DiagIdFromName(std::string_view name) {
  for (size_t i = 0; i < kDiagTable.size(); ++i) {
    if (kDiagTable[i].name == name) return static_cast<DiagId>(i);
  }
  return std::nullopt;
}

Diagnostic& DiagnosticEngine::Add(DiagId id, SourceRange range, std::string message) {
  Diagnostic d;
  d.id = id;
  d.severity = Info(id).severity;
  d.range = range;
  d.message = std::move(message);
  Keep(std::move(d));
  return dropped_ > 0 ? scratch_ : diags_.back();
}

void DiagnosticEngine::Keep(Diagnostic d) {
  if (d.severity == Severity::Error) ++errors_;
  if (d.severity == Severity::Warning) ++warnings_;
  if (dropped_ == 0 && diags_.size() < limits::kMaxDiagnostics) {
    diags_.push_back(std::move(d));
    return;
  }
  if (dropped_ == 0) {
    Diagnostic more;
    more.id = DiagId::CliMoreDiagnostics;
    more.severity = Info(more.id).severity;
    diags_.push_back(std::move(more));
  }
  ++dropped_;
  diags_.back().message = MoreMessage(dropped_);
  scratch_ = std::move(d);
}

void DiagnosticEngine::Clear() {
  diags_.clear();
  errors_ = warnings_ = dropped_ = 0;
}

void DiagnosticEngine::SortByOffset() {
  auto end = diags_.end() - (dropped_ > 0 ? 1 : 0);
  std::stable_sort(diags_.begin(), end, [](const Diagnostic& a, const Diagnostic& b) {
    return a.range.begin < b.range.begin;
  });
}

void DiagnosticEngine::Absorb(DiagnosticEngine&& other) {
  const size_t kept = other.diags_.size() - (other.dropped_ > 0 ? 1 : 0);
  // What `other` only counted stays counted here.
  size_t errors = other.errors_, warnings = other.warnings_;
  for (size_t i = 0; i < kept; ++i) {
    if (other.diags_[i].severity == Severity::Error) --errors;
    if (other.diags_[i].severity == Severity::Warning) --warnings;
  }
  for (size_t i = 0; i < kept; ++i) Keep(std::move(other.diags_[i]));
  errors_ += errors;
  warnings_ += warnings;
  if (other.dropped_ > 0) {
    if (dropped_ == 0) {
      Diagnostic more;
      more.id = DiagId::CliMoreDiagnostics;
      more.severity = Info(more.id).severity;
      diags_.push_back(std::move(more));
    }
    dropped_ += other.dropped_;
    diags_.back().message = MoreMessage(dropped_);
  }
  other.Clear();
}

std::string FormatText(const SourceManager& sm, const Diagnostic& d) {
  std::string out = fmt::format("{}: {}: {} [{}]", Location(sm, d.range), SeverityName(d.severity),
                                d.message, Info(d.id).name);
  for (const auto& n : d.notes)
    out += fmt::format("\n{}: note: {}", Location(sm, n.range), n.message);
  return out;
}

std::string JsonEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string FormatJson(const SourceManager& sm, const Diagnostic& d) {
  std::string file = d.range.Valid() ? sm.File(d.range.file).Name() : "";
  std::string notes;
  for (const auto& n : d.notes) {
    if (!notes.empty()) notes += ",";
    notes += fmt::format(R"({{"range":{},"message":"{}"}})", JsonRange(sm, n.range),
                         JsonEscape(n.message));
  }
  std::string fixit = "null";
  if (d.fixit) {
    fixit = fmt::format(R"({{"range":{},"replacement":"{}"}})", JsonRange(sm, d.fixit->range),
                        JsonEscape(d.fixit->replacement));
  }
  return fmt::format(
      R"({{"file":"{}","range":{},"severity":"{}","id":"{}","message":"{}","notes":[{}],"fixit":{}}})",
      JsonEscape(file), JsonRange(sm, d.range), SeverityName(d.severity), Info(d.id).name,
      JsonEscape(d.message), notes, fixit);
}

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (std::tolower(static_cast<unsigned char>(a[i - 1])) !=
                                  std::tolower(static_cast<unsigned char>(b[j - 1])));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string DidYouMean(std::string_view word, const std::vector<std::string_view>& candidates) {
  size_t best = SIZE_MAX;
  std::string_view best_name;
  for (auto c : candidates) {
    size_t d = EditDistance(word, c);
    if (d < best) {
      best = d;
      best_name = c;
    }
  }
  size_t allowed = std::max<size_t>(1, word.size() / 3);
  if (best_name.empty() || best > allowed) return {};
  return fmt::format("; did you mean `{}`?", Lower(best_name));
}

}  // namespace ilmr
