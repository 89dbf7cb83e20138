// Matching a command's arguments to one of its catalog forms, and checking
// the values that are constant against the robot model. A bare word becomes
// the first of: a keyword of the parameter, a sensor / object / identifier
// the model defines (when the parameter accepts one), a free name, a
// variable, a variable's value. Optional parameters are tried both taken and
// skipped, and the best match over all forms wins: one with no errors, then
// the one with the fewest and mildest, then (for failures) the one that got
// furthest.
#include <cmath>

#include "frontend/checker_impl.h"
#include "grammar/ascii.h"

namespace ilmr::check {
namespace {

int Rank(const FormMatch& m) {
  if (m.failed) return 2;
  return m.weight > 0 ? 1 : 0;
}

// True when `a` is a better match than `b`; ties keep `b` unless `a` came first.
bool Better(const FormMatch& a, const FormMatch& b) {
  if (Rank(a) != Rank(b)) return Rank(a) < Rank(b);
  if (a.failed) return a.placed > b.placed;
  if (a.weight != b.weight) return a.weight < b.weight;
  return a.numbers_from_names < b.numbers_from_names;
}

bool IsInteger(double v) {
  return std::floor(v) == v && std::fabs(v) < 1e9;
}

std::string CountText(const FormSpec& form) {
  size_t min = 0, max = 0, group = 0;
  for (const auto& p : form.params) {
    if (p.repeat) {
      ++group;
      continue;
    }
    ++max;
    if (!p.optional) ++min;
  }
  if (group > 0) {
    if (min == 0 && group == 1) return "any number of";
    return fmt::format("{} plus a multiple of {}", min, group);
  }
  if (min == max) return fmt::format("{}", min);
  return fmt::format("{} to {}", min, max);
}

std::string FormList(const CommandSpec& spec) {
  std::vector<std::string_view> forms;
  for (const auto& f : spec.forms) forms.push_back(f.syntax);
  return BacktickList(forms, " or ");
}

}  // namespace

std::string Checker::ArgText(const Arg& a) const {
  if (!a.range.Valid()) return "nothing";
  return fmt::format("`{}`", Trim(sm_.Text(a.range)));
}

void Checker::MatchCommandArgs(Stmt& s, const CommandSpec& spec) {
  cmd_name_ = spec.name;
  cmd_range_ = s.callee_range;
  std::vector<FormMatch> all;
  size_t best = 0;
  for (size_t f = 0; f < spec.forms.size(); ++f) {
    all.push_back(MatchForm(spec.forms[f], s.args));
    if (f > 0 && Better(all[f], all[best])) best = f;
  }
  if (all.empty()) return;
  if (all[best].failed) {
    ReportFailure(s, spec, all, best);
    return;
  }
  s.form = static_cast<int>(best);
  ApplyPlan(s, spec, all[best]);
}

void Checker::ReportFailure(const Stmt& s, const CommandSpec& spec,
                            const std::vector<FormMatch>& all, size_t best) {
  size_t ties = 0;
  for (const auto& m : all) ties += (m.placed == all[best].placed) ? 1 : 0;
  if (all.size() > 1 && (ties > 1 || all[best].placed == 0)) {
    SourceRange where = s.args.empty() ? s.callee_range : s.args.front().range;
    diags_.Emit(DiagId::CheckNoMatchingForm, where, spec.name, FormList(spec));
    return;
  }
  Emit(all[best].failure);
}

FormMatch Checker::MatchForm(const FormSpec& form, const std::vector<Arg>& args) const {
  FormMatch m;
  m.used.assign(form.params.size(), false);
  return MatchFrom(form, args, 0, 0, 0, std::move(m));
}

FormMatch Checker::MatchFrom(const FormSpec& form, const std::vector<Arg>& args, size_t ai,
                             size_t pi, size_t rep, FormMatch m) const {
  const auto& params = form.params;
  auto fail = [&](PendingDiag d) {
    m.failed = true;
    m.placed = ai;
    m.failure = std::move(d);
    return m;
  };
  auto place = [](FormMatch& into, size_t param, ArgFit fit) {
    into.used[param] = true;
    into.weight += fit.weight;
    into.numbers_from_names += fit.number_from_name ? 1 : 0;
    into.plan.push_back({static_cast<int>(param), std::move(fit)});
  };
  for (; ai < args.size(); ++ai) {
    const Arg& a = args[ai];
    if (!a.key.empty()) {
      if (!PlaceKeyed(form, a, ai, m)) return m;
      continue;
    }
    while (pi < params.size() && !params[pi].key.empty()) ++pi;
    if (pi >= params.size()) {
      return fail(Pending(DiagId::CheckArgCount, a.range, cmd_name_, CountText(form), args.size()));
    }
    const ParamSpec& p = params[pi];
    if (p.repeat) {
      size_t group = params.size() - pi;
      size_t index = pi + rep % group;
      ArgFit fit = Fit(params[index], a);
      if (fit.kind == FitKind::No) {
        return fail(Pending(DiagId::CheckArgKind, a.range, ai + 1, cmd_name_,
                            AcceptText(params[index]), ArgText(a)));
      }
      place(m, index, std::move(fit));
      ++rep;
      continue;
    }
    ArgFit fit = Fit(p, a);
    if (p.optional) {
      FormMatch skip = MatchFrom(form, args, ai, pi + 1, rep, m);
      if (fit.kind == FitKind::No) {
        // Nothing after it took this argument either: say what belongs
        // here (`speed(0.5,0.5)`: argument 2 must be `w`), not the count.
        if (skip.failed && skip.placed == ai && skip.failure.id == DiagId::CheckArgCount) {
          skip.failure =
              Pending(DiagId::CheckArgKind, a.range, ai + 1, cmd_name_, AcceptText(p), ArgText(a));
        }
        return skip;
      }
      FormMatch take = m;
      place(take, pi, std::move(fit));
      take = MatchFrom(form, args, ai + 1, pi + 1, rep, std::move(take));
      return Better(skip, take) ? skip : take;
    }
    if (fit.kind == FitKind::No) {
      return fail(
          Pending(DiagId::CheckArgKind, a.range, ai + 1, cmd_name_, AcceptText(p), ArgText(a)));
    }
    place(m, pi, std::move(fit));
    ++pi;
  }
  Finish(form, args, rep, m);
  return m;
}

bool Checker::PlaceKeyed(const FormSpec& form, const Arg& a, size_t ai, FormMatch& m) const {
  std::string_view name = cmd_name_;
  std::vector<std::string_view> keys;
  for (size_t j = 0; j < form.params.size(); ++j) {
    const ParamSpec& p = form.params[j];
    if (p.key.empty()) continue;
    keys.push_back(p.key);
    if (p.key != a.key) continue;
    ArgFit fit = m.used[j] ? ArgFit{} : Fit(p, a);
    if (fit.kind == FitKind::No) break;
    m.used[j] = true;
    m.weight += fit.weight;
    m.plan.push_back({static_cast<int>(j), std::move(fit)});
    return true;
  }
  m.failed = true;
  m.placed = ai;
  bool known = false;
  for (auto k : keys) known = known || k == a.key;
  if (keys.empty()) {
    m.failure = Pending(DiagId::CheckArgKind, a.key_range, ai + 1, name, "a positional argument",
                        fmt::format("`{}=`", a.key));
  } else if (!known) {
    std::vector<std::string> with_eq;
    for (auto k : keys) with_eq.push_back(fmt::format("{}=", k));
    std::vector<std::string_view> views(with_eq.begin(), with_eq.end());
    m.failure = Pending(DiagId::CheckUnknownNamedArg, a.key_range, a.key, name,
                        BacktickList(views, " or "));
    std::string fix = Suggestion(a.key, keys);
    for (size_t j = 0; j < form.params.size(); ++j) {
      if (form.params[j].key == fix && m.used[j]) fix.clear();
    }
    if (!fix.empty()) m.failure.fixit = FixIt{a.key_range, fix};
  } else {
    m.failure =
        Pending(DiagId::CheckArgKind, a.range, ai + 1, name, "given once, as a number", ArgText(a));
  }
  return false;
}

void Checker::Finish(const FormSpec& form, const std::vector<Arg>& args, size_t rep,
                     FormMatch& m) const {
  size_t group = 0;
  bool missing = false;
  for (size_t j = 0; j < form.params.size(); ++j) {
    const ParamSpec& p = form.params[j];
    if (p.repeat) ++group;
    if (!p.repeat && !p.optional && !m.used[j]) missing = true;
  }
  if (group > 0 && rep % group != 0) missing = true;
  if (!missing) return;
  m.failed = true;
  m.placed = args.size();
  m.failure = Pending(DiagId::CheckArgCount, cmd_range_, cmd_name_, CountText(form), args.size());
}

ArgFit Checker::Fit(const ParamSpec& p, const Arg& a) const {
  ArgFit fit;
  if (!a.value) {
    if (p.accept & kAcceptText) {
      fit.kind = FitKind::Clean;
      fit.role = ArgRole::Text;
    }
    return fit;
  }
  const Expr& e = *a.value;
  if (e.kind == ExprKind::Name) {
    if (auto w = FitWord(p, e.name, e.range)) return *w;
    return fit;
  }
  if (e.kind == ExprKind::Number && (p.accept & kAcceptSensor) && !(p.accept & kAcceptNumber) &&
      IsInteger(e.number)) {
    fit.role = ArgRole::Sensor;
    if (const DeviceSpec* dev = model_.FindDeviceById(static_cast<int>(e.number))) {
      fit.kind = FitKind::Clean;
      fit.device = dev->id;
      fit.word = dev->name;
    } else {
      fit.kind = FitKind::Soft;
      fit.weight = 2;
      fit.diag = Pending(DiagId::CheckUnknownSensor, e.range, fmt::format("{}", e.number), "");
    }
    return fit;
  }
  if ((p.accept & kAcceptNumber) && e.kind != ExprKind::Error) {
    fit.kind = FitKind::Clean;
    fit.role = ArgRole::Number;
  }
  return fit;
}

std::optional<ArgFit> Checker::FitWord(const ParamSpec& p, const std::string& w,
                                       SourceRange r) const {
  ArgFit fit;
  fit.kind = FitKind::Clean;
  fit.word = w;
  if ((p.accept & kAcceptKeyword) && IsChoice(p, w)) {
    fit.role = ArgRole::Keyword;
    fit.word = AsciiLower(w);
    return fit;
  }
  if (p.accept & kAcceptSensor) {
    if (const DeviceSpec* dev = model_.FindDevice(w)) {
      fit.role = ArgRole::Sensor;
      fit.device = dev->id;
      return fit;
    }
  }
  if ((p.accept & kAcceptObject) && model_.FindObject(w)) {
    fit.role = ArgRole::Object;
    return fit;
  }
  if (p.accept & kAcceptIdentifier) {
    if (auto v = model_.FindIdentifier(w)) {
      fit.role = ArgRole::Identifier;
      fit.ident_value = *v;
      return fit;
    }
  }
  if (!IsKnownVariable(w)) {
    if (auto near = NearMiss(p, w, r)) return near;
  }
  bool known = IsKnownVariable(w);
  // A parameter that takes a name or a variable (init's subsystem): a word
  // the task uses as a variable is that variable.
  if ((p.accept & kAcceptName) && (p.accept & kAcceptVariable) && known) {
    fit.role = ArgRole::Variable;
    return fit;
  }
  if (p.accept & kAcceptName) {
    fit.role = ArgRole::Name;
    return fit;
  }
  if (p.accept & kAcceptVariable) {
    fit.role = ArgRole::Variable;
    if (!known) fit.kind = FitKind::Soft, fit.weight = 2;
    return fit;
  }
  if (p.accept & kAcceptNumber) {
    fit.role = ArgRole::Number;
    fit.number_from_name = true;
    if (!known && !ModelConstant(model_, w)) fit.kind = FitKind::Soft, fit.weight = 2;
    return fit;
  }
  return std::nullopt;
}

// A bare word that is no keyword, sensor, object or identifier where the
// parameter wants one: a typo when a close name exists (weight 1, preferred
// to reading an unknown variable), otherwise an error of its own when the
// parameter accepts nothing else a word could be.
std::optional<ArgFit> Checker::NearMiss(const ParamSpec& p, const std::string& w,
                                        SourceRange r) const {
  bool open = p.accept & (kAcceptName | kAcceptVariable | kAcceptNumber);
  ArgFit fit;
  fit.kind = FitKind::Soft;
  fit.word = w;
  auto make = [&](ArgRole role, std::vector<std::string_view> names, int weight, DiagId id,
                  auto... head) -> std::optional<ArgFit> {
    std::string fix = Suggestion(w, names);
    if (open && fix.empty()) return std::nullopt;
    fit.role = role;
    fit.weight = fix.empty() ? weight : 1;
    if constexpr (sizeof...(head) == 0) {
      fit.diag = Pending(id, r, w, fix.empty() ? "" : fmt::format("; did you mean `{}`?", fix));
    } else {
      fit.diag = Pending(id, r, w, head...);
    }
    if (!fix.empty()) fit.diag->fixit = FixIt{r, fix};
    return fit;
  };
  if (p.accept & kAcceptKeyword) {
    auto choices = Choices(p);
    if (auto f = make(ArgRole::Keyword, choices, 3, DiagId::CheckUnknownKeyword, p.name, cmd_name_,
                      BacktickList(choices, " or "))) {
      return f;
    }
  }
  if (p.accept & kAcceptSensor) {
    std::vector<std::string_view> names;
    for (const auto& d : model_.devices) names.push_back(d.name);
    if (auto f = make(ArgRole::Sensor, names, 2, DiagId::CheckUnknownSensor)) return f;
  }
  if (p.accept & kAcceptObject) {
    std::vector<std::string_view> names;
    for (const auto& o : model_.objects) names.push_back(o.name);
    if (auto f = make(ArgRole::Object, names, 2, DiagId::CheckUnknownObject)) return f;
  }
  if (p.accept & kAcceptIdentifier) {
    std::vector<std::string_view> names;
    for (const auto& [n, v] : model_.identifiers) names.push_back(n);
    if (auto f = make(ArgRole::Identifier, names, 2, DiagId::CheckUnknownIdentifier)) return f;
  }
  return std::nullopt;
}

void Checker::ApplyPlan(Stmt& s, const CommandSpec& spec, const FormMatch& m) {
  const FormSpec& form = spec.forms[static_cast<size_t>(s.form)];
  for (size_t i = 0; i < s.args.size() && i < m.plan.size(); ++i) {
    Arg& a = s.args[i];
    const ArgPlan& plan = m.plan[i];
    a.param = plan.param;
    a.role = plan.fit.role;
    a.word = plan.fit.word;
    a.device_id = plan.fit.device;
    if (a.role == ArgRole::Identifier) {
      a.is_const = true;
      a.const_value = plan.fit.ident_value;
    }
    if (plan.fit.diag) Emit(*plan.fit.diag);
  }
  for (Arg& a : s.args) CheckArgValue(s, spec, form.params[static_cast<size_t>(a.param)], a);
}

void Checker::CheckArgValue(const Stmt& s, const CommandSpec& spec, const ParamSpec& p, Arg& a) {
  switch (a.role) {
    case ArgRole::Number:
      CheckExpr(a.value.get());
      if (auto v = Fold(a.value.get())) {
        a.is_const = true;
        a.const_value = *v;
        CheckRange(s, spec, p, a);
      }
      break;
    case ArgRole::Variable:
      ReadName(a.word, a.range, spec.id == CommandId::Wait ? ReadKind::Wait : ReadKind::Whole);
      break;
    case ArgRole::Name:
      mentioned_.insert(a.word);
      if (spec.id == CommandId::Record) records_open_.push_back(a.range);
      break;
    case ArgRole::Keyword:
      if (spec.id == CommandId::Record) records_close_.push_back(a.range);
      break;
    case ArgRole::Text:
      breaks_.push_back({Trim(a.text), a.range});
      break;
    default:
      break;
  }
}

void Checker::CheckRange(const Stmt& s, const CommandSpec& spec, const ParamSpec& p,
                         const Arg& arg) {
  double v = arg.const_value;
  // Point at the value, not at a `c=` key in front of it.
  SourceRange at = arg.value ? arg.value->range : arg.range;
  auto out = [&](double lo, double hi) { return v < lo || v > hi; };
  // A limit refused names the model and the file it came from.
  const std::string where = ModelWhere(model_);
  // The fix-it of an out-of-range value: the nearest value the robot allows.
  auto clamp = [&](Diagnostic& d, double lo, double hi) {
    d.fixit = FixIt{at, fmt::format("{}", v < lo ? lo : hi)};
  };
  switch (p.range) {
    case RangeKind::None:
      break;
    case RangeKind::Speed:
      if (std::fabs(v) > model_.max_speed)
        clamp(diags_.Emit(DiagId::CheckSpeedAboveMax, at, v, model_.max_speed, where),
              -model_.max_speed, model_.max_speed);
      break;
    case RangeKind::Curvature:
      if (std::fabs(v) > model_.max_curvature)
        clamp(diags_.Emit(DiagId::CheckCurvatureAboveMax, at, v, model_.max_curvature, where),
              -model_.max_curvature, model_.max_curvature);
      break;
    case RangeKind::HeadingDeg:
      if (out(-180, 180)) clamp(diags_.Emit(DiagId::CheckHeadingOutOfRange, at, v), -180, 180);
      break;
    case RangeKind::BodyRoll:
      if (out(model_.body_roll_min, model_.body_roll_max))
        clamp(diags_.Emit(DiagId::CheckBodyPoseOutOfRange, at, "roll", v, model_.body_roll_min,
                          model_.body_roll_max, p.unit, where),
              model_.body_roll_min, model_.body_roll_max);
      break;
    case RangeKind::BodyPitch:
      if (out(model_.body_pitch_min, model_.body_pitch_max))
        clamp(diags_.Emit(DiagId::CheckBodyPoseOutOfRange, at, "pitch", v, model_.body_pitch_min,
                          model_.body_pitch_max, p.unit, where),
              model_.body_pitch_min, model_.body_pitch_max);
      break;
    case RangeKind::Clearance:
      if (out(model_.clearance_min, model_.clearance_max))
        clamp(diags_.Emit(DiagId::CheckBodyPoseOutOfRange, at, "clearance", v, model_.clearance_min,
                          model_.clearance_max, p.unit, where),
              model_.clearance_min, model_.clearance_max);
      break;
    case RangeKind::ActuatorValue:
      for (const Arg& other : s.args) {
        if (other.role != ArgRole::Sensor) continue;
        const DeviceSpec* dev = model_.FindDeviceById(other.device_id);
        if (dev && out(dev->min, dev->max))
          clamp(diags_.Emit(DiagId::CheckActuatorOutOfRange, at, v, dev->name, dev->min, dev->max,
                            where),
                dev->min, dev->max);
      }
      break;
    case RangeKind::Positive:
      if (v <= 0)
        diags_.Emit(DiagId::CheckValueOutOfRange, at, p.name, v, spec.name, "0 (exclusive)", "∞",
                    p.unit);
      break;
    case RangeKind::NonNegative:
      if (v >= 0) break;
      if (spec.id == CommandId::Wait) {
        clamp(diags_.Emit(DiagId::CheckNegativeWait, at, Trim(sm_.Text(arg.range))), 0, 0);
      } else {
        clamp(diags_.Emit(DiagId::CheckValueOutOfRange, at, p.name, v, spec.name, 0, "∞", p.unit),
              0, 0);
      }
      break;
  }
}

void Checker::Emit(const PendingDiag& p) {
  auto& d = diags_.Add(p.id, p.range, p.message);
  d.fixit = p.fixit;
}

}  // namespace ilmr::check
