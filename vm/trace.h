// The VM's trace: a structured stream of events (trace_events.def) with tick
// and source location, and its two printed forms: one line of text per event
// for people and golden tests, and JSON lines for tools. The VM emits events
// to a TraceSink only when one is set, so an untraced run pays one branch.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"

namespace ilmr {

enum class EventKind : uint8_t {
#define EVENT(name, json, meaning) name,
#include "vm/trace_events.def"
  kCount
};

std::string_view EventName(EventKind k);
std::string_view OutcomeName(Outcome o);
std::string_view FieldName(Field f);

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
  std::string detail;
};

class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void OnEvent(const Event& e) = 0;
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
