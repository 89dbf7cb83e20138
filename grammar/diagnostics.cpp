// The diagnostic registry's table, the engine that collects diagnostics, and
// their text and JSON forms.
#include "grammar/diagnostics.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <nlohmann/json.hpp>

#include "grammar/ascii.h"
#include "grammar/limits.h"

namespace ilmr {
namespace {

constexpr std::array<DiagInfo, static_cast<size_t>(DiagId::kCount)> kDiagTable = {{
#define DIAG(id, sev, tmpl) {#id, Severity::sev, tmpl},
#include "grammar/diagnostics.def"
}};

std::string Location(const SourceManager& sm, SourceRange r) {
  if (!r.Valid()) return "ilmr";
  LineCol lc = sm.Begin(r);
  return fmt::format("{}:{}:{}", sm.File(r.file).Name(), lc.line, lc.col);
}

// JSON (nlohmann-json, the project's one JSON library), keys in the
// documented order.
using OrderedJson = nlohmann::ordered_json;

OrderedJson JsonRange(const SourceManager& sm, SourceRange r) {
  if (!r.Valid()) return nullptr;
  LineCol b = sm.Begin(r), e = sm.End(r);
  return {{"start", {{"line", b.line}, {"col", b.col}}},
          {"end", {{"line", e.line}, {"col", e.col}}}};
}

std::string Dump(const OrderedJson& j) {
  // Bytes that are not UTF-8 (a binary file read as a task) become U+FFFD
  // rather than invalid JSON.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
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
  return NameIn(kSeverityNames, s);
}

std::optional<DiagId> DiagIdFromName(std::string_view name) {
  for (size_t i = 0; i < kDiagTable.size(); ++i) {
    if (kDiagTable[i].name == name) return static_cast<DiagId>(i);
  }
  return std::nullopt;
}

std::string ErrorText(const Error& e) {
  return e.id ? fmt::format("{} [{}]", e.message, Info(*e.id).name) : e.message;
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

namespace {
OrderedJson DiagnosticJson(const SourceManager& sm, const Diagnostic& d) {
  OrderedJson notes = OrderedJson::array();
  for (const auto& n : d.notes)
    notes.push_back({{"range", JsonRange(sm, n.range)}, {"message", n.message}});
  OrderedJson fixit = nullptr;
  if (d.fixit)
    fixit = {{"range", JsonRange(sm, d.fixit->range)}, {"replacement", d.fixit->replacement}};
  OrderedJson j{{"file", d.range.Valid() ? sm.File(d.range.file).Name() : ""},
                {"range", JsonRange(sm, d.range)},
                {"severity", std::string(SeverityName(d.severity))},
                {"id", std::string(Info(d.id).name)},
                {"message", d.message},
                {"notes", std::move(notes)},
                {"fixit", std::move(fixit)}};
  return j;
}
}  // namespace

std::string FormatJson(const SourceManager& sm, const Diagnostic& d) {
  return Dump(DiagnosticJson(sm, d));
}

std::string FormatJsonArray(const SourceManager& sm, const std::vector<Diagnostic>& ds) {
  OrderedJson all = OrderedJson::array();
  for (const Diagnostic& d : ds) all.push_back(DiagnosticJson(sm, d));
  return all.dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
}

size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t sub = prev[j - 1] + (AsciiLower(a[i - 1]) != AsciiLower(b[j - 1]));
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
  return fmt::format("; did you mean `{}`?", AsciiLower(best_name));
}

}  // namespace ilmr
