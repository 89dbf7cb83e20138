// RobotStack and BringToRest (robot_stack.h).
#include "host/robot_stack.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <stdexcept>

namespace ilmr::host {

RobotStack::RobotStack(Body& body, const RobotModel& model, StackOptions options)
    : model_(model),
      body_(body),
      hal_(body.Backend(), model_, options.hal),
      env_(hal_, model_),
      motion_(body) {
  env_.SetMotionObserver(&motion_);
  runtime::RegisterRuntimeCommands(registry_);
  VmConfig config = runtime::VmConfigFor(model_, &env_);
  config.live = options.live;
  vm_ = std::make_unique<Vm>(registry_, config);
  start_ = Now();
  contacts_seen_ = body_.Contacts();
}

RobotStack::~RobotStack() {
  // The VM may end what still runs when destroyed: nothing to trace then.
  vm_->SetTrace(nullptr);
}

void RobotStack::Load(const Program& p, Vm::ProgramTrust trust) {
  vm_->Load(p, trust);
}

void RobotStack::HaltAll(HaltCause cause) {
  if (!vm_->Finished()) vm_->OutsideBreak("");
  halt_ = cause;
}

void RobotStack::Step() {
  // 1. The e-stop halts every task before the tick (H-13).
  if (!latch_halted_ && (body_.Backend().EStopPressed() || hal_.InEStop())) {
    HaltAll(HaltCause::EStop);
    latch_halted_ = true;
  }
  // 2-4. The VM (and the start-up rule of the safety sources), the runtime,
  // the body.
  vm_->Tick();
  hal_.SuperviseSources(vm_->MovementHolder() != nullptr);
  env_.Tick();
  hal_.GuardField();
  body_.Advance(vm_->Dt());
  // 5. A new contact.
  if (const size_t c = body_.Contacts(); c > contacts_seen_) {
    contacts_seen_ = c;
    HaltAll(HaltCause::Contact);
  }
  // 6. A latched protective stop, once the movement has had its control period.
  if (const auto& cause = hal_.ProtectiveStopCause(); cause && !latch_halted_) {
    if (hal_.InEStop()) {
      HaltAll(HaltCause::EStop);
      latch_halted_ = true;
    } else if (Now() > cause->stamp + runtime::kControlPeriod + vm_->Dt()) {
      HaltAll(HaltCause::ProtectiveStop);
      latch_halted_ = true;
    }
  }
  // 7. The observers.
  Notify();
}

void RobotStack::StepWithoutTask() {
  env_.Tick();
  hal_.GuardField();
  body_.Advance(vm_->Dt());
  Notify();
}

void RobotStack::Notify() {
  for (StepObserver* o : observers_) o->OnStep(*this);
}

void RobotStack::RemoveObserver(StepObserver* o) {
  std::erase(observers_, o);
}

hal::Verdict RobotStack::ResetProtectiveStop() {
  if (!hal_.InProtectiveStop())
    return hal::Verdict::Refuse(DiagId::RunProtectiveStop, "no protective stop to reset");
  hal::Verdict v = hal_.ResetProtectiveStop();
  if (v) {
    latch_halted_ = false;
    halt_ = HaltCause::None;
  }
  return v;
}

double RobotStack::Speed() const {
  const std::optional<BodyState> s = body_.State();
  return s ? s->speed : 0.0;
}

bool RobotStack::AtRest() const {
  return std::fabs(Speed()) < kAtRest;
}

Thrown Describe(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    return {"out of memory", true};
  } catch (const std::exception& x) {
    return {x.what(), false};
  } catch (...) {
    return {"unknown error", false};
  }
}

RestResult BringToRest(RobotStack& stack, Pacer* pacer, double max_wait,
                       const std::function<bool()>& cut_short) {
  std::exception_ptr failed;
  bool cut = false;
  try {
    runtime::RuntimeEnv& env = stack.Env();
    env.Drive().BeginStop();
    // Bounded in robot time and, should the robot's clock stand still, in
    // steps (one tick of robot time each).
    const double until = stack.Now() + max_wait;
    const auto max_steps = static_cast<long>(std::ceil(max_wait / stack.Dt())) + 1;
    for (long step = 0; step < max_steps && stack.Now() < until; ++step) {
      if (stack.AtRest() && !env.Drive().Stopping()) break;
      if (cut_short && cut_short()) {
        cut = true;
        break;
      }
      stack.StepWithoutTask();
      if (pacer != nullptr) pacer->Wait();
    }
  } catch (...) {
    failed = std::current_exception();  // nothing here may throw again
  }
  stack.GetBody().StopNow();
  RestResult r;
  r.at_rest = !failed && !cut && stack.AtRest();
  try {
    if (failed) {
      r.note = fmt::format("the stop ramp failed ({}); the robot was stopped at once instead",
                           Describe(failed).what);
    } else if (cut) {
      r.note = "the stop ramp was cut short; the robot was stopped at once instead";
    } else if (!r.at_rest) {
      r.note = fmt::format("the robot did not come to rest within {} s of the end", max_wait);
    }
  } catch (...) {
    r.note = "out of memory";
  }
  return r;
}

}  // namespace ilmr::host
