// Scripted command doubles for VM tests: a fake movement that travels a
// number of metres at a fixed step per tick (so it takes N ticks), a fake
// sensor that reports at an absolute tick T, and instant commands. What each
// does is looked up in a Script by the call site's source text (or command
// name); every call the VM makes on them is logged so tests can assert the
// order of start / tick / halt / suspend / resume.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vm/command.h"
#include "vm/vm.h"

namespace ilmr::test {

struct FakeSpec {
  double metres = 1.0;        // movement: path length
  double step = 0.1;          // movement: metres per tick
  bool linkable = false;      // movement: can plan from a handover
  uint64_t report_tick = 0;   // sensor: absolute tick it reports at (0: never)
  uint64_t report_after = 0;  // sensor: or this many ticks after its start (0: not used)
  uint64_t every = 0;         // sensor: `forever`: reports every N ticks and keeps running
  double value = 1.0;         // sensor: reading written to value
  Pose pose;                  // sensor: where the found thing is (x, y, h)
  bool has_pose = false;
  Pose place;  // sensor: the place the pose stands for (a door's opening), if has_place
  bool has_place = false;
  double start_value = NAN;  // sensor: a first reading written at Start
  bool fail = false;         // ends with Failed instead of Done
  uint64_t ticks = 0;        // instant/other: ticks until done (0: at Start)
  bool rereads = false;      // sensor: a one-shot reading the VM may read again (Rereads)
  double slope = 0;          // sensor: the reading rises this much per tick
};

struct Script {
  std::map<std::string, FakeSpec> by_text;  // the call site's lowercase source text
  std::map<std::string, FakeSpec> by_name;  // command name
  std::vector<std::string> log;             // "12 tick goahead(3)" ...
  // The numeric arguments each movement started with, by source text (the
  // last start of that text): what a skill's parameters arrived as.
  std::map<std::string, std::vector<double>> started_with;

  FakeSpec Find(const CommandContext& ctx) const {
    auto t = by_text.find(std::string(ctx.SourceText()));
    if (t != by_text.end()) return t->second;
    auto n = by_name.find(std::string(Spec(ctx.Id()).name));
    return n != by_name.end() ? n->second : FakeSpec{};
  }
  void Log(const CommandContext& ctx, const std::string& what) {
    log.push_back(std::to_string(ctx.Tick()) + " " + what + " " + std::string(ctx.SourceText()));
  }
};

class FakeMove : public MovementCommand {
 public:
  explicit FakeMove(Script& s) : script_(s) {}
  CommandStatus Start(CommandContext& ctx) override {
    spec_ = script_.Find(ctx);
    std::vector<double>& numbers = script_.started_with[std::string(ctx.SourceText())];
    numbers.clear();
    for (const ArgValue& v : ctx.Args())
      if (v.kind == ArgValue::Kind::Number) numbers.push_back(v.number);
    // goahead(d) goes d metres unless the script says otherwise.
    const ArgValue* d = ctx.Id() == CommandId::Goahead ? ctx.Arg("distance") : nullptr;
    if (d != nullptr && d->kind == ArgValue::Kind::Number &&
        script_.by_text.count(std::string(ctx.SourceText())) == 0)
      spec_.metres = std::fabs(d->number);
    // A movement to a variable (gotoxy(v), turn(v), approach(v)) heads for its pose.
    const ArgValue* a = nullptr;
    for (const ArgValue& v : ctx.Args())
      if (a == nullptr && v.kind == ArgValue::Kind::Variable) a = &v;
    if (a != nullptr) {
      goal_ = {a->var.Get(Field::X), a->var.Get(Field::Y), a->var.Get(Field::H)};
      script_.Log(ctx, "goal " + std::to_string(goal_.x));
    }
    script_.Log(ctx, ctx.LinkedFrom() != nullptr ? "start-linked" : "start");
    return CommandStatus::Running;
  }
  CommandStatus Tick(CommandContext& ctx) override {
    done_ = std::min(spec_.metres, done_ + spec_.step);
    ctx.SetDist(done_);
    ctx.SetValue(done_);
    if (done_ + 1e-9 < spec_.metres) return CommandStatus::Running;
    ctx.SetPose(goal_);
    script_.Log(ctx, "arrive");
    return spec_.fail ? CommandStatus::Failed : CommandStatus::Done;
  }
  void Halt(CommandContext& ctx) override { script_.Log(ctx, "halt"); }
  void Suspend(CommandContext& ctx) override { script_.Log(ctx, "suspend"); }
  void Resume(CommandContext& ctx) override { script_.Log(ctx, "resume"); }
  double RemainingPath() const override { return spec_.metres - done_; }
  Pose FinalPose() const override { return goal_; }
  bool CanLinkFrom(const Handover&, CommandContext& ctx) override {
    return script_.Find(ctx).linkable;
  }

 private:
  Script& script_;
  FakeSpec spec_;
  double done_ = 0;
  Pose goal_;
};

class FakeSensor : public Command {
 public:
  explicit FakeSensor(Script& s) : script_(s) {}
  CommandStatus Start(CommandContext& ctx) override {
    spec_ = script_.Find(ctx);
    script_.Log(ctx, "start");
    if (spec_.report_after > 0) spec_.report_tick = ctx.Tick() + spec_.report_after;
    if (spec_.every > 0) spec_.report_tick = ctx.Tick() + spec_.every;
    if (!std::isnan(spec_.start_value)) ctx.SetValue(spec_.start_value);
    return Check(ctx);
  }
  CommandStatus Tick(CommandContext& ctx) override { return Check(ctx); }
  void Halt(CommandContext& ctx) override { script_.Log(ctx, "halt"); }
  bool Rereads(CommandContext&) const override { return spec_.rereads; }

 private:
  CommandStatus Check(CommandContext& ctx) {
    if (spec_.report_tick == 0 || ctx.Tick() < spec_.report_tick) return CommandStatus::Running;
    ctx.SetValue(spec_.value + spec_.slope * static_cast<double>(ctx.Tick()));
    if (spec_.has_pose) ctx.SetPose(spec_.pose);
    if (spec_.has_place) ctx.SetPlace(spec_.place.x, spec_.place.y);
    script_.Log(ctx, "report");
    if (spec_.every > 0) {
      // Keeps looking: each find sets status so `wait(v)` and `if(v)` see it.
      ctx.Write(Field::Status, 1);
      spec_.report_tick = ctx.Tick() + spec_.every;
      spec_.pose.x += 1;
      return CommandStatus::Running;
    }
    return spec_.fail ? CommandStatus::Failed : CommandStatus::Done;
  }
  Script& script_;
  FakeSpec spec_;
};

// Ends after spec.ticks ticks (0: at Start).
class FakeInstant : public Command {
 public:
  explicit FakeInstant(Script& s) : script_(s) {}
  CommandStatus Start(CommandContext& ctx) override {
    spec_ = script_.Find(ctx);
    script_.Log(ctx, "start");
    return spec_.ticks == 0 ? Finish() : CommandStatus::Running;
  }
  CommandStatus Tick(CommandContext& ctx) override {
    script_.Log(ctx, "tick");
    return ++ticked_ >= spec_.ticks ? Finish() : CommandStatus::Running;
  }
  void Halt(CommandContext& ctx) override { script_.Log(ctx, "halt"); }
  void Suspend(CommandContext& ctx) override { script_.Log(ctx, "suspend"); }
  void Resume(CommandContext& ctx) override { script_.Log(ctx, "resume"); }

 private:
  CommandStatus Finish() const { return spec_.fail ? CommandStatus::Failed : CommandStatus::Done; }
  Script& script_;
  FakeSpec spec_;
  uint64_t ticked_ = 0;
};

// Every catalog command gets a double: movements FakeMove, sensor and
// findtarget FakeSensor, the rest FakeInstant.
inline CommandRegistry FakeRegistry(Script& s) {
  CommandRegistry r;
  for (const CommandSpec& c : Catalog()) {
    if (c.statement) continue;
    if (c.movement) {
      r.Register(c.id, [&s](const CallSite&) { return std::make_unique<FakeMove>(s); });
    } else if (c.id == CommandId::Sensor || c.id == CommandId::FindTarget) {
      r.Register(c.id, [&s](const CallSite&) { return std::make_unique<FakeSensor>(s); });
    } else {
      r.Register(c.id, [&s](const CallSite&) { return std::make_unique<FakeInstant>(s); });
    }
  }
  return r;
}

}  // namespace ilmr::test
