// JSON forms of the live interpreter (json_forms.h).
#include "tools/live/json_forms.h"

#include <fmt/format.h>

#include <cmath>

#include "grammar/command_catalog.h"
#include "grammar/geometry.h"

namespace ilmr::live {
namespace {

// JSON has no NaN or infinity: such a number is null.
nlohmann::json Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

std::string DiagnosticText(const SourceManager& sm, const Diagnostic& d) {
  std::string text = FormatText(sm, d);
  // Live fragments are all named <live>; the position is within the input.
  constexpr std::string_view kLive = "<live>:";
  for (size_t at = text.find(kLive); at != std::string::npos; at = text.find(kLive, at))
    text.erase(at, kLive.size());
  return text;
}

nlohmann::json DiagnosticJson(const SourceManager& sm, const Diagnostic& d) {
  nlohmann::json j;
  j["id"] = std::string(Info(d.id).name);
  j["severity"] = std::string(SeverityName(d.severity));
  if (d.range.Valid()) {
    LineCol b = sm.Begin(d.range);
    LineCol e = sm.End(d.range);
    j["line"] = b.line;
    j["col"] = b.col;
    j["end_line"] = e.line;
    j["end_col"] = e.col;
  }
  j["message"] = d.message;
  j["text"] = DiagnosticText(sm, d);
  return j;
}

std::string_view StatusWord(LineStatus s) {
  return NameIn(kLineStatusNames, s);
}

nlohmann::json LineResultJson(const LiveSession& session, const LineResult& r) {
  nlohmann::json j;
  j["status"] = std::string(StatusWord(r.status));
  j["message"] = r.message;
  j["diagnostics"] = nlohmann::json::array();
  for (const Diagnostic& d : r.diagnostics)
    j["diagnostics"].push_back(DiagnosticJson(session.Sources(), d));
  j["commands"] = nlohmann::json::array();
  for (uint32_t site : r.sites) {
    const CallSite& s = session.Prog().sites.at(site);
    nlohmann::json c;
    c["id"] = site;
    c["name"] = std::string(Spec(s.command).name);
    c["line"] = s.pos.line;
    c["col"] = s.pos.col;
    if (s.binding >= 0) c["var"] = session.Prog().variables.at(static_cast<size_t>(s.binding));
    j["commands"].push_back(std::move(c));
  }
  return j;
}

nlohmann::json EventJson(const Event& e) {
  nlohmann::json j;
  j["tick"] = e.tick;
  j["event"] = std::string(EventName(e.kind));  // the field names of --events (vm/trace.h)
  if (e.pos.line != 0) {
    j["line"] = e.pos.line;
    j["col"] = e.pos.col;
  }
  j["fiber"] = e.fiber;
  if (e.site != UINT32_MAX) j["command"] = e.site;
  if (!e.subject.empty()) j["subject"] = e.subject;
  if (!e.var.empty()) j["var"] = e.var;
  if (e.outcome != Outcome::None) j["outcome"] = std::string(OutcomeName(e.outcome));
  if (e.has_value) j["value"] = Number(e.value);
  if (!e.detail.empty()) j["detail"] = e.detail;
  if (e.id) j["id"] = std::string(Info(*e.id).name);
  return j;
}

nlohmann::json PoseJson(uint64_t tick, double t, const hal::Pose& p, double speed, double cmd_v) {
  return {{"tick", tick},
          {"t", Number(t)},
          {"x", Number(p.x)},
          {"y", Number(p.y)},
          {"h_deg", Number(p.h * kDegPerRad)},
          {"v", Number(speed)},
          {"cmd_v", Number(cmd_v)}};
}

namespace {

nlohmann::json CommandJson(const CommandInfo& c) {
  nlohmann::json j{{"id", c.site},
                   {"name", c.name},
                   {"state", c.state},
                   {"movement", c.movement},
                   {"started_tick", c.started_tick}};
  if (!c.var.empty()) j["var"] = c.var;
  return j;
}

}  // namespace

nlohmann::json VariablesJson(const std::vector<VariableInfo>& vars) {
  nlohmann::json out = nlohmann::json::array();
  for (const VariableInfo& v : vars) {
    out.push_back({{"name", v.name},
                   {"status", Number(v.status)},
                   {"ok", Number(v.ok)},
                   {"x", Number(v.x)},
                   {"y", Number(v.y)},
                   {"h", Number(v.h)},
                   {"value", Number(v.value)},
                   {"dist", Number(v.dist)}});
  }
  return out;
}

nlohmann::json StatusJson(const StatusInfo& s) {
  nlohmann::json j;
  j["tick"] = s.tick;
  j["pose"] = PoseJson(s.tick, s.time, s.pose, s.speed, s.cmd_v);
  j["stopped"] = s.stopped;
  j["accepts_input"] = s.accepts_input;
  j["movement"] = s.movement ? CommandJson(*s.movement) : nlohmann::json(nullptr);
  j["queued"] = s.queued;
  j["commands"] = nlohmann::json::array();
  for (const CommandInfo& c : s.commands) j["commands"].push_back(CommandJson(c));
  j["variables"] = VariablesJson(s.variables);
  j["held"] = s.held;
  j["collisions"] = s.collisions;
  j["protective_stop"] =
      s.protective_stop.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.protective_stop);
  j["estop_pressed"] = s.estop_pressed;
  return j;
}

}  // namespace ilmr::live
