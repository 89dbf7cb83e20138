// The VM's trace: a structured stream of events (trace_events.def) with tick
// and source location, and its two printed forms: one line of text per event
// for people and golden tests, and JSON lines for tools. The VM emits events
// to a TraceSink only when one is set and only the kinds it asked for
// (TraceSink::Interest), so an untraced run, or one whose sink wants only
// command events, builds nothing for a variable write or a block.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"
#include "grammar/diagnostics.h"

namespace ilmr {

enum class EventKind : uint8_t {
#define EVENT(name, json, meaning) name,
#include "vm/trace_events.def"
  kCount
};

std::string_view EventName(EventKind k);
std::string_view OutcomeName(Outcome o);

struct Event {
  uint64_t tick = 0;
  EventKind kind = EventKind::TaskStarted;
  SourcePos pos;
  uint32_t fiber = 0;
  uint32_t site = UINT32_MAX;  // command events: the call site (Program::sites)
  std::string subject;         // command name, block label or variable name
  std::string var;             // the bound variable, if any
  Outcome outcome = Outcome::None;
  bool has_value = false;
  double value = 0;
  // The text shown after the event. A runtime error's or a command note's
  // ends with ` [Id]`, and `id` holds that registry id (SetError): tools
  // read the field, never the text.
  std::string detail;
  std::optional<DiagId> id;
};

// Makes `e` show `err`: its text (ErrorText) as the detail, its id as the id.
void SetError(Event& e, const Error& err);

// A set of event kinds, one bit per EventKind.
using EventMask = uint64_t;
static_assert(static_cast<unsigned>(EventKind::kCount) <= 64, "EventMask has 64 bits");
constexpr EventMask EventBit(EventKind k) {
  return EventMask{1} << static_cast<unsigned>(k);
}
inline constexpr EventMask kAllEvents = ~EventMask{0};

class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void OnEvent(const Event& e) = 0;
  // The kinds this sink wants (all unless it says otherwise). The VM builds
  // and delivers only these, and reads the set on every event, so a sink
  // may narrow or widen it at any time (a client subscribing).
  EventMask Interest() const { return interest_; }
  void SetInterest(EventMask m) { interest_ = m; }

 private:
  EventMask interest_ = kAllEvents;
};

// Keeps every event (tests, tools that print at the end).
class TraceRecorder : public TraceSink {
 public:
  void OnEvent(const Event& e) override { events_.push_back(e); }
  const std::vector<Event>& Events() const { return events_; }
  void Clear() { events_.clear(); }

 private:
  std::vector<Event> events_;
};

// `   12  3:5  command_started goahead var=ok outcome=done value=1.5  detail`
// (tick, line:col, kind, then what the event has). `files` names positions
// when there is more than one file.
std::string FormatEventText(const Event& e);
// One JSON object on one line.
std::string FormatEventJson(const Event& e, const std::vector<std::string>& files);
std::string FormatTraceText(const std::vector<Event>& events);

}  // namespace ilmr
