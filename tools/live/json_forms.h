// The JSON forms of the live interpreter's answers (nlohmann-json): a line's
// answer with its diagnostics and the commands it added, VM events, status
// and variables. The planner link sends them; docs/LIVE.md shows each.
#pragma once

#include <nlohmann/json.hpp>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "tools/live/live_robot.h"
#include "tools/live/live_session.h"
#include "vm/trace.h"

namespace ilmr::live {

// {"id","severity","line","col","end_line","end_col","message","text"}:
// `text` is the printed `line:col: error: message [Id]` form.
nlohmann::json DiagnosticJson(const SourceManager& sm, const Diagnostic& d);
// The printed form without the fragment's file name: `1:9: error: … [Id]`.
std::string DiagnosticText(const SourceManager& sm, const Diagnostic& d);
// {"status": accepted|held|rejected, "message", "diagnostics", "commands"}.
nlohmann::json LineResultJson(const LiveSession& session, const LineResult& r);
std::string_view StatusWord(LineStatus s);
nlohmann::json EventJson(const Event& e);
nlohmann::json StatusJson(const StatusInfo& s);
nlohmann::json VariablesJson(const std::vector<VariableInfo>& vars);
// {"tick","t","x","y","h_deg","v","cmd_v"}: v the measured speed, cmd_v the
// speed the HAL last commanded (the first output of a started movement).
nlohmann::json PoseJson(uint64_t tick, double t, const hal::Pose& p, double speed, double cmd_v);

}  // namespace ilmr::live
