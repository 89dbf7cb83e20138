// The command registry and the CommandContext a command sees (command.h);
// the context forwards to the Vm, which owns variables and the trace.
#include "vm/command.h"

#include "grammar/diagnostics.h"
#include "vm/vm.h"

namespace ilmr {

void CommandRegistry::Register(CommandId id, CommandFactory factory) {
  auto i = static_cast<size_t>(id);
  if (i < factories_.size()) factories_[i] = std::move(factory);
}

bool CommandRegistry::Has(CommandId id) const {
  auto i = static_cast<size_t>(id);
  return i < factories_.size() && static_cast<bool>(factories_[i]);
}

std::unique_ptr<Command> CommandRegistry::Create(const CallSite& site) const {
  if (!Has(site.command)) return nullptr;
  return factories_[static_cast<size_t>(site.command)](site);
}

uint64_t CommandContext::Tick() const {
  return vm_.TickCount();
}
double CommandContext::Time() const {
  return vm_.Time();
}
double CommandContext::Dt() const {
  return vm_.Dt();
}
CommandId CommandContext::Id() const {
  return Site().command;
}
const CallSite& CommandContext::Site() const {
  return vm_.SiteOf(rec_);
}
std::span<const ArgValue> CommandContext::Args() const {
  return rec_.args;
}

const FormSpec* FormOf(const CallSite& site) {
  if (site.command >= CommandId::kCount) return nullptr;
  const CommandSpec& spec = Spec(site.command);
  return site.form < spec.forms.size() ? &spec.forms[site.form] : nullptr;
}

bool FormHas(const CallSite& site, std::string_view name) {
  const FormSpec* form = FormOf(site);
  return form != nullptr && FindParam(*form, name).has_value();
}

const FormSpec* CommandContext::MatchedForm() const {
  return FormOf(Site());
}

void CommandContext::NoteMisread(std::string_view name) const {
  const FormSpec* form = MatchedForm();
  vm_.CommandNote(rec_, RunError(DiagId::RunParamNotInForm, Spec(Id()).name, name,
                                 form != nullptr ? form->syntax : "?"));
}

const ArgValue* CommandContext::Arg(std::string_view name) const {
  const FormSpec* form = MatchedForm();
  std::optional<uint8_t> param = form != nullptr ? FindParam(*form, name) : std::nullopt;
  if (!param) {
    NoteMisread(name);
    return nullptr;
  }
  for (const ArgValue& a : rec_.args) {
    if (a.param == *param) return &a;
  }
  return nullptr;
}

std::vector<const ArgValue*> CommandContext::ArgsFor(std::string_view name) const {
  const FormSpec* form = MatchedForm();
  std::optional<uint8_t> param = form != nullptr ? FindParam(*form, name) : std::nullopt;
  std::vector<const ArgValue*> out;
  if (!param) {
    NoteMisread(name);
    return out;
  }
  for (const ArgValue& a : rec_.args) {
    if (a.param == *param) out.push_back(&a);
  }
  return out;
}

bool CommandContext::FormHas(std::string_view name) const {
  if (!AnyFormHas(Spec(Id()), name)) NoteMisread(name);
  return ilmr::FormHas(Site(), name);
}

std::string_view CommandContext::Word(const ArgValue& a) const {
  const auto& strings = vm_.Prog().strings;
  return a.index < strings.size() ? std::string_view(strings[a.index]) : std::string_view();
}

std::string_view CommandContext::Name(const ArgValue& a) const {
  if (a.kind == ArgValue::Kind::Word) return Word(a);
  const auto& strings = vm_.Prog().strings;
  return a.name < strings.size() ? std::string_view(strings[a.name]) : std::string_view();
}

std::string_view CommandContext::SourceText() const {
  const auto& strings = vm_.Prog().strings;
  uint32_t t = Site().text;
  return t < strings.size() ? std::string_view(strings[t]) : std::string_view();
}

const VarFields& CommandContext::Variable(uint32_t index) const {
  return vm_.Variable(index);
}
CommandEnv* CommandContext::Env() const {
  return vm_.Config().env;
}
const Handover* CommandContext::LinkedFrom() const {
  return rec_.linked ? &rec_.handover : nullptr;
}
double CommandContext::LinkDistance() const {
  return vm_.Config().link_distance;
}
bool CommandContext::Bound() const {
  return Site().binding >= 0;
}

void CommandContext::Write(Field field, double value) {
  vm_.WriteField(rec_, field, value);
}

void CommandContext::SetPose(const Pose& p) {
  Write(Field::X, p.x);
  Write(Field::Y, p.y);
  Write(Field::H, p.h);
}

void CommandContext::SetPlace(double x, double y) {
  vm_.WritePlace(rec_, x, y);
}

bool CommandContext::SetVariablePose(std::string_view name, const Pose& p) {
  if (!vm_.WriteNamed(rec_, name, Field::X, p.x)) return false;
  vm_.WriteNamed(rec_, name, Field::Y, p.y);
  vm_.WriteNamed(rec_, name, Field::H, p.h);
  vm_.WriteNamed(rec_, name, Field::Status, 1);
  return true;
}

void CommandContext::ClearVariable(uint32_t index) {
  vm_.ClearVariable(index);
}

void CommandContext::Note(const Error& note) {
  vm_.CommandNote(rec_, note);
}

CommandStatus CommandContext::Fail(const Error& why) {
  Note(why);
  return CommandStatus::Failed;
}

}  // namespace ilmr
