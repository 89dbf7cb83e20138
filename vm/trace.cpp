// Names and printed forms of trace events (see trace.h).
#include "vm/trace.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "grammar/diagnostics.h"

namespace ilmr {
namespace {

struct EventRow {
  std::string_view json;
  std::string_view meaning;
};

constexpr EventRow kEvents[] = {
#define EVENT(name, json, meaning) {json, meaning},
#include "vm/trace_events.def"
};
static_assert(std::size(kEvents) == static_cast<size_t>(EventKind::kCount));

// Shortest text that reads back as the same double: golden files stay stable.
std::string Num(double v) {
  return fmt::format("{}", v);
}

}  // namespace

std::string_view EventName(EventKind k) {
  auto i = static_cast<size_t>(k);
  return i < std::size(kEvents) ? kEvents[i].json : "?";
}

std::string_view OutcomeName(Outcome o) {
  return NameIn(kOutcomeNames, o);
}

void SetError(Event& e, const Error& err) {
  e.detail = ErrorText(err);
  e.id = err.id;
}

std::string FormatEventText(const Event& e) {
  std::string out =
      fmt::format("{:>6} {:>3}:{:<3} {}", e.tick, e.pos.line, e.pos.col, EventName(e.kind));
  if (!e.subject.empty()) out += " " + e.subject;
  if (!e.var.empty()) out += " var=" + e.var;
  if (e.outcome != Outcome::None) out += fmt::format(" outcome={}", OutcomeName(e.outcome));
  if (e.has_value) out += " value=" + Num(e.value);
  if (!e.detail.empty()) out += "  " + e.detail;
  return out;
}

std::string FormatEventJson(const Event& e, const std::vector<std::string>& files) {
  // nlohmann-json (the project's JSON library), keys in the documented order.
  nlohmann::ordered_json j{{"tick", e.tick}, {"event", std::string(EventName(e.kind))}};
  if (e.pos.file < files.size()) j["file"] = files[e.pos.file];
  j["line"] = e.pos.line;
  j["col"] = e.pos.col;
  j["fiber"] = e.fiber;
  if (!e.subject.empty()) j["subject"] = e.subject;
  if (!e.var.empty()) j["var"] = e.var;
  if (e.outcome != Outcome::None) j["outcome"] = std::string(OutcomeName(e.outcome));
  // JSON has no inf or nan.
  if (e.has_value) j["value"] = std::isfinite(e.value) ? nlohmann::ordered_json(e.value) : nullptr;
  if (!e.detail.empty()) j["detail"] = e.detail;
  // A runtime error's or a command note's registry id.
  if (e.id) j["id"] = std::string(Info(*e.id).name);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string FormatTraceText(const std::vector<Event>& events) {
  std::string out;
  for (const Event& e : events) {
    out += FormatEventText(e);
    out += '\n';
  }
  return out;
}

}  // namespace ilmr
