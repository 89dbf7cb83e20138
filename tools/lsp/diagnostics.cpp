// Diagnostics (pushed and pulled) and the code actions made from the
// checker's fix-its. Each LSP diagnostic carries the registry id as `code`,
// the severity, and the notes as related locations. Findings inside a
// library skill the task reaches are shown at the task's call of that
// skill's file, and robot-model problems at the `// robot:` line.
#include <fmt/format.h>

#include "grammar/ascii.h"
#include "tools/lsp/server.h"

namespace ilmr::lsp {
namespace {

int LspSeverity(Severity s) {
  switch (s) {
    case Severity::Error:
      return 1;
    case Severity::Warning:
      return 2;
    case Severity::Note:
      return 3;
  }
  return 1;
}

// The line of the `// robot:` directive, or 0.
uint32_t DirectiveLine(const Document& doc) {
  for (uint32_t i = 0; i < doc.LineCount(); ++i) {
    std::string_view l = doc.Line(i);
    size_t b = l.find_first_not_of(" \t");
    if (b == std::string_view::npos) continue;
    if (l.substr(b, 2) != "//") break;
    if (AsciiLower(l).find("robot:") != std::string::npos) return i;
  }
  return 0;
}

bool RangeOutOfValue(DiagId id) {
  switch (id) {
    case DiagId::CheckSpeedAboveMax:
    case DiagId::CheckCurvatureAboveMax:
    case DiagId::CheckBodyPoseOutOfRange:
    case DiagId::CheckActuatorOutOfRange:
    case DiagId::CheckHeadingOutOfRange:
    case DiagId::CheckValueOutOfRange:
    case DiagId::CheckNegativeWait:
      return true;
    default:
      return false;
  }
}

}  // namespace

Json Server::Diagnostics(const OpenDocument& d, const Analysis& a) {
  Json out = Json::array();
  auto item = [&](const Diagnostic& diag, Json range, std::string message) {
    Json j = {{"range", std::move(range)},
              {"severity", LspSeverity(diag.severity)},
              {"code", Info(diag.id).name},
              {"source", "ilmr"},
              {"message", std::move(message)}};
    Json related = Json::array();
    for (const auto& n : diag.notes) {
      if (!n.range.Valid()) continue;
      related.push_back({{"location", Location(d, a, n.range)}, {"message", n.message}});
    }
    if (!related.empty()) j["relatedInformation"] = related;
    return j;
  };
  uint32_t directive = DirectiveLine(d.doc);
  Json directive_range =
      RangeJson(d.doc, d.doc.LineStart(directive),
                d.doc.LineStart(directive) + static_cast<uint32_t>(d.doc.Line(directive).size()));
  for (const Diagnostic& p : a.model_problems) {
    out.push_back(item(p, directive_range, fmt::format("robot `{}`: {}", a.robot, p.message)));
  }
  for (const Diagnostic& diag : a.diags.All()) {
    if (diag.range.Valid() && diag.range.file == a.file) {
      out.push_back(item(diag, RangeJson(d.doc, diag.range.begin, diag.range.end), diag.message));
      continue;
    }
    if (!diag.range.Valid()) {
      out.push_back(item(diag, directive_range, diag.message));
      continue;
    }
    // In a library file: at the first call of a skill of that file.
    Json range = RangeJson(d.doc, 0, 0);
    for (const Occurrence& o : a.occurrences) {
      if (o.kind != OccKind::SkillCall) continue;
      int k = a.skills.Find(o.name);
      if (k >= 0 && a.skills.At(k).name_range.file == diag.range.file) {
        range = RangeJson(d.doc, o.range.begin, o.range.end);
        break;
      }
    }
    LineCol lc = a.sm.Begin(diag.range);
    Json j = item(diag, range,
                  fmt::format("in {}:{}:{}: {}", a.sm.File(diag.range.file).Name(), lc.line, lc.col,
                              diag.message));
    Json related = j.value("relatedInformation", Json::array());
    related.insert(related.begin(),
                   {{"location", Location(d, a, diag.range)}, {"message", diag.message}});
    j["relatedInformation"] = related;
    out.push_back(std::move(j));
  }
  return out;
}

void Server::Publish(OpenDocument& d) {
  Analysis& a = Analyzed(d);
  d.published = true;
  send_(rpc::Notify(
      "textDocument/publishDiagnostics",
      {{"uri", d.doc.Uri()}, {"version", d.doc.Version()}, {"diagnostics", Diagnostics(d, a)}}));
}

Json Server::PullDiagnostics(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  std::string id = std::to_string(d.serial);
  if (params.contains("previousResultId") && params["previousResultId"] == id) {
    return {{"kind", "unchanged"}, {"resultId", id}};
  }
  return {{"kind", "full"}, {"resultId", id}, {"items", Diagnostics(d, a)}};
}

Json Server::CodeActions(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  const Json& r = params.at("range");
  uint32_t from = OffsetOf(d, r.at("start"));
  uint32_t to = OffsetOf(d, r.at("end"));
  Json actions = Json::array();
  Json all = Diagnostics(d, a);
  size_t index = a.model_problems.size();
  for (const Diagnostic& diag : a.diags.All()) {
    const Json& lsp_diag = all[index++];
    if (!diag.fixit || diag.fixit->range.file != a.file) continue;
    const FixIt& fix = *diag.fixit;
    if (fix.range.end < from || fix.range.begin > to) continue;
    std::string old(a.Text(fix.range));
    std::string title =
        RangeOutOfValue(diag.id)
            ? fmt::format("Change `{}` to `{}`, the robot's limit", old, fix.replacement)
            : fmt::format("Replace `{}` with `{}`", old, fix.replacement);
    Json edit = {{"range", RangeJson(d.doc, fix.range.begin, fix.range.end)},
                 {"newText", fix.replacement}};
    actions.push_back({{"title", title},
                       {"kind", "quickfix"},
                       {"isPreferred", true},
                       {"diagnostics", Json::array({lsp_diag})},
                       {"edit", {{"changes", {{d.doc.Uri(), Json::array({edit})}}}}}});
  }
  return actions;
}

}  // namespace ilmr::lsp
