// The command interface: how the VM starts, ticks and halts an elementary
// command without knowing what it does (BehaviorTree.CPP's
// StatefulActionNode). A command is created per start by a factory from the
// CommandRegistry, keyed by the catalog's CommandId (the catalog is the only
// list of commands); the runtime fills the registry, tests fill it with
// scripted doubles. A command never blocks or sleeps: Start and Tick return
// Running, Done or Failed; Halt is the controlled-stop path the VM takes for
// break, priority and a forced end. Arguments arrive evaluated (numbers,
// words, variables' fields); a movement command's arguments are evaluated
// when it gets the movement lock. What a command reports goes through its
// CommandContext: the bound variable's fields (x, y, h, value, dist) and
// notes for the trace.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"
#include "grammar/command_catalog.h"
#include "grammar/diagnostics.h"
#include "grammar/geometry.h"

namespace ilmr {

class Vm;
struct CommandRecord;

enum class CommandStatus : uint8_t { Running, Done, Failed };

// The fields of a global variable (seed Table 8 plus ok), indexed by Field.
struct VarFields {
  std::array<double, static_cast<size_t>(Field::kCount)> f{};
  // True once a command wrote x, y or h: `==` then compares positions.
  bool has_pose = false;
  // The place the pose stands for, when a command knows one other than the
  // pose itself — a door: the centre of its opening, the same from either
  // side, while the pose lies half a robot length through it. `==` between
  // two variables that both have a place compares the places.
  bool has_place = false;
  double place_x = 0;
  double place_y = 0;

  double Get(Field which) const { return f[static_cast<size_t>(which)]; }
  void Set(Field which, double v) { f[static_cast<size_t>(which)] = v; }
  bool Status() const { return Get(Field::Status) != 0; }
  Outcome Ok() const { return static_cast<Outcome>(static_cast<int>(Get(Field::Ok))); }
};

// One evaluated argument of a call site.
struct ArgValue {
  enum class Kind : uint8_t { Number, Variable, Word, Device };
  Kind kind = Kind::Number;
  uint8_t param = 0;    // index of the parameter in the matched form
  uint32_t index = 0;   // Variable: variable index; Word/Device: string index
  int32_t device = -1;  // Device: the model's id
  double number = 0;    // Number
  VarFields var;        // Variable: its fields when the argument was evaluated
  // String index of the name the argument was written as where it has one
  // (SiteArg::word: a device's name, the identifier a number was folded
  // from), else kNone.
  uint32_t name = kNone;
};

// What a movement that links hands to the next one: where the previous path
// ends and how much of it was left when the link was made.
struct Handover {
  Pose final_pose;
  double remaining = 0;  // m
};

// Opaque services of the runtime (HAL access, world model); the VM only
// passes the pointer through. The runtime derives from it.
class CommandEnv {
 public:
  virtual ~CommandEnv() = default;
};

// A command's view of the VM while it is started, ticked or halted. Valid
// only for the duration of the call it is passed to.
class CommandContext {
 public:
  CommandContext(Vm& vm, CommandRecord& rec) : vm_(vm), rec_(rec) {}

  uint64_t Tick() const;
  // Virtual time in seconds (it goes on while the task is stopped).
  double Time() const;
  // Seconds per tick.
  double Dt() const;
  CommandId Id() const;
  const CallSite& Site() const;
  std::span<const ArgValue> Args() const;
  // Arguments by the catalog's parameter names (grammar ReadName: the key,
  // `d`, or the name, `distance`), resolved against the form the call
  // matched; never by position, so reordering forms or parameters in the
  // catalog does not change what a command reads. A name the matched form
  // does not have is a fault of the command: it reads as not given and
  // notes RunParamNotInForm (tests/commands/arg_names_test.cpp runs every
  // form of every command and fails on that note).
  //
  // The argument given for parameter `name`, or null when it was not given.
  const ArgValue* Arg(std::string_view name) const;
  // Every argument given for a repeated parameter (createpath's `x`), in order.
  std::vector<const ArgValue*> ArgsFor(std::string_view name) const;
  // Whether the matched form has a parameter `name`: which form was matched,
  // by what it means (turn's `side` form, locate's `field` form). A name no
  // form of the command has notes RunParamNotInForm.
  bool FormHas(std::string_view name) const;
  std::string_view Word(const ArgValue& a) const;
  // The name an argument was written as: a word's text, a device's name, the
  // identifier a number was folded from; empty when it has none.
  std::string_view Name(const ArgValue& a) const;
  // The statement's source text, lowercase.
  std::string_view SourceText() const;
  // A variable's current fields (for commands that follow a moving target).
  const VarFields& Variable(uint32_t index) const;
  CommandEnv* Env() const;
  // Set when this movement starts by taking over from a linked predecessor.
  const Handover* LinkedFrom() const;
  double LinkDistance() const;

  // The bound variable; writes are ignored when the command is not bound.
  bool Bound() const;
  void Write(Field field, double value);
  void SetValue(double v) { Write(Field::Value, v); }
  void SetDist(double d) { Write(Field::Dist, d); }
  void SetPose(const Pose& p);
  // The place the pose stands for (VarFields::has_place): what `==` compares.
  void SetPlace(double x, double y);
  // Writes x, y, h and status 1 into the global variable `name` (lowercase),
  // as savepos(name) does; false when the program has no such variable.
  bool SetVariablePose(std::string_view name, const Pose& p);
  // Resets a variable of the task as `clear(v)` does (init(variable)).
  void ClearVariable(uint32_t index);
  // A line for the trace (why a command failed or refused its arguments),
  // with its registry id.
  void Note(const Error& note);
  // Notes why the command fails and returns Failed: `return ctx.Fail(...)`.
  CommandStatus Fail(const Error& why);
  template <typename... Args>
  CommandStatus Fail(DiagId id, const Args&... args) {
    return Fail(RunError(id, args...));
  }

 private:
  Vm& vm_;
  CommandRecord& rec_;

  const FormSpec* MatchedForm() const;
  void NoteMisread(std::string_view name) const;
};

// The form a call site matched, or null for a malformed site.
const FormSpec* FormOf(const CallSite& site);
// Whether the form a call site matched has a parameter `name` (for a
// factory choosing the command that implements that form).
bool FormHas(const CallSite& site, std::string_view name);

class MovementCommand;

class Command {
 public:
  virtual ~Command() = default;
  // Called once, when the command starts (a movement: when it gets the lock).
  // Done or Failed here ends it at once; Running keeps it active.
  virtual CommandStatus Start(CommandContext& ctx) = 0;
  // Called once per tick while active and not suspended.
  virtual CommandStatus Tick(CommandContext& ctx) = 0;
  // Controlled stop: the command ends now (outcome broken). A movement hands
  // the robot a deceleration within the model's limits, never a jump to zero.
  virtual void Halt(CommandContext& ctx) = 0;
  // `stop` (the running movement, actuator and manipulate): come to a
  // controlled standstill or hold the request, keeping state; not ticked
  // until `cont` calls Resume (a movement re-plans from where it stands).
  virtual void Suspend(CommandContext&) {}
  virtual void Resume(CommandContext&) {}
  virtual MovementCommand* AsMovement() { return nullptr; }
  // A one-shot reading that can read again (ILMR-NOTES "Failures": a
  // one-shot reading under a watching guard stays live). Asked when it ended
  // done; when true the VM keeps it, and while a pending `if` guard reads
  // its variable it ticks it again every tick (Tick; no events but its
  // notes), so the variable holds the newest reading. A Tick that fails
  // ends the watch (its note says why).
  virtual bool Rereads(CommandContext&) const { return false; }
};

// What linking needs (notes "Movement lock"). Before the VM ticks the running
// movement, when its remaining path is within the link distance and another
// movement is queued, it evaluates the next one's arguments and asks the next
// whether it can compute its path from the handover (CanLinkFrom), then asks
// the running one to hand over (HandOver). When both agree, the running one
// ends (outcome done, event `linked`) and the next starts at once with
// ctx.LinkedFrom() set: no stop in between.
class MovementCommand : public Command {
 public:
  MovementCommand* AsMovement() final { return this; }
  // Metres of path left (a large number when open-ended).
  virtual double RemainingPath() const = 0;
  virtual Pose FinalPose() const = 0;
  virtual bool HandOver(const MovementCommand& /*next*/, CommandContext& /*ctx*/) { return true; }
  // Asked of the queued command (its context carries its fresh arguments).
  virtual bool CanLinkFrom(const Handover& /*from*/, CommandContext& /*ctx*/) { return false; }
};

using CommandFactory = std::function<std::unique_ptr<Command>(const CallSite&)>;

// The factories, one per CommandId at most. A start of a command without a
// factory ends that command with outcome failed and a trace note.
class CommandRegistry {
 public:
  void Register(CommandId id, CommandFactory factory);
  bool Has(CommandId id) const;
  std::unique_ptr<Command> Create(const CallSite& site) const;

 private:
  std::array<CommandFactory, static_cast<size_t>(CommandId::kCount)> factories_;
};

}  // namespace ilmr
