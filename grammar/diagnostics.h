// Diagnostics: the registry expanded from diagnostics.def, the collected
// diagnostics of a run, and their two printed forms — the
// `file:line:col: severity: message [Id]` line editors and CI parse, and JSON.
#pragma once

#include <fmt/format.h>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/enum_names.h"
#include "grammar/result.h"
#include "grammar/source.h"

namespace ilmr {

// clang-format off
#define ILMR_SEVERITIES(X) X(Note, "note") X(Warning, "warning") X(Error, "error")
// clang-format on
enum class Severity : uint8_t { ILMR_SEVERITIES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kSeverityNames[] = {ILMR_SEVERITIES(ILMR_ENUM_NAME)};

enum class DiagId : uint16_t {
#define DIAG(id, sev, tmpl) id,
#include "grammar/diagnostics.def"
  kCount
};

struct DiagInfo {
  std::string_view name;
  Severity severity;
  std::string_view tmpl;
};

const DiagInfo& Info(DiagId id);
std::string_view SeverityName(Severity s);
// Looks an id up by its printed name; nullopt when there is none.
std::optional<DiagId> DiagIdFromName(std::string_view name);

// A run-time error: `id` with its template filled from args.
template <typename... Args>
Error RunError(DiagId id, const Args&... args) {
  return Error(id, fmt::format(fmt::runtime(Info(id).tmpl), args...));
}
// An error as users see it, in the form every runtime_error event and
// command note has: the message, then ` [Id]` when it has one (tools and the
// language server match the id, as they match check-time ones).
std::string ErrorText(const Error& e);

struct FixIt {
  SourceRange range;
  std::string replacement;
};

struct Diagnostic {
  DiagId id{};
  Severity severity = Severity::Error;
  SourceRange range;
  std::string message;
  struct Note {
    SourceRange range;
    std::string message;
  };
  std::vector<Note> notes;
  std::optional<FixIt> fixit;
};

class DiagnosticEngine {
 public:
  // Emits `id` at `range` with the template's placeholders filled from args.
  template <typename... Args>
  Diagnostic& Emit(DiagId id, SourceRange range, const Args&... args) {
    return Add(id, range, fmt::format(fmt::runtime(Info(id).tmpl), args...));
  }
  // Keeps at most limits::kMaxDiagnostics; past that a diagnostic is only
  // counted, and the last entry of All() is one CliMoreDiagnostics note
  // saying how many were not kept. The returned reference is then a scratch
  // diagnostic (notes added to it go nowhere).
  Diagnostic& Add(DiagId id, SourceRange range, std::string message);

  // The diagnostics kept, in order of emission (see Add).
  const std::vector<Diagnostic>& All() const { return diags_; }
  // How many diagnostics were counted but not kept.
  size_t Dropped() const { return dropped_; }
  size_t ErrorCount() const { return errors_; }
  size_t WarningCount() const { return warnings_; }
  bool HasErrors() const { return errors_ > 0; }
  void Clear();
  // Orders the kept diagnostics by their start offset (stable; for the
  // diagnostics of one file), the closing CliMoreDiagnostics note staying last.
  void SortByOffset();
  // Moves every diagnostic of `other` into this engine (the cap applies;
  // counts include what `other` did not keep).
  void Absorb(DiagnosticEngine&& other);

 private:
  void Keep(Diagnostic d);

  std::vector<Diagnostic> diags_;
  size_t errors_ = 0;
  size_t warnings_ = 0;
  size_t dropped_ = 0;
  Diagnostic scratch_;
};

// `file:line:col: error: message [Id]` followed by its notes, one per line.
std::string FormatText(const SourceManager& sm, const Diagnostic& d);
// One JSON object: file, range {start, end} with 1-based line/col, severity,
// id, message, notes, and fixit {range, replacement} where known.
std::string FormatJson(const SourceManager& sm, const Diagnostic& d);
// All of them as one JSON array (`ilmrc check --format json`), indented.
std::string FormatJsonArray(const SourceManager& sm, const std::vector<Diagnostic>& ds);

// "did you mean `x`?" against a list of candidates (edit distance); empty when
// nothing is close. Case-insensitive.
std::string DidYouMean(std::string_view word, const std::vector<std::string_view>& candidates);
size_t EditDistance(std::string_view a, std::string_view b);

}  // namespace ilmr
