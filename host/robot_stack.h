// RobotStack: the one robot stack every way in drives — `ilmr-run` on the
// simulator and on a ROS 2 robot, the live REPL and planner link, ilmr-mcp's
// sessions, the experiments, the command tests and the fuzz targets. It
// assembles body → HAL → runtime → VM once, runs one tick in one order with
// one set of safety rules, and brings the robot to rest in one way.
//
//   host::SimBody body(world, model, {.seed = 7});
//   host::RobotStack stack(body, model);
//   stack.Load(program, Vm::ProgramTrust::Verified);
//   while (!stack.Machine().Finished() && stack.Halt() == host::HaltCause::None) stack.Step();
//   host::BringToRest(stack, /*pacer=*/nullptr, host::kMaxSettle);
//
// One Step(), in this order:
//  1. The e-stop first (BAD-INPUTS H-13): while the robot's emergency stop
//     is pressed, or the HAL has latched it, every task is halted before the
//     VM ticks, so no command meets the latch first and fails on it.
//  2. The VM ticks: commands start, run and end; movements drive through the
//     HAL, which refuses whatever could harm the robot. Until every safety
//     source (odometry, the scanner) has given one valid reading, the HAL
//     holds every motion command (BAD-INPUTS H-02): while a movement holds
//     the lock — driving or held by obstacle avoidance — the wait is noted
//     (RunAwaitingSensors) and, past the source's timeout, it is the
//     protective stop of rule 6 (RunSensorNeverValid).
//  3. The runtime ticks: the stop ramp between movements, the seen-space
//     map, an open recording.
//  3a. The protective field guards the drive (hal/protective_field.h): the
//     command that goes to the robot is what it can stop from before
//     anything on the way its body sweeps — slowed, stopped, or resumed
//     after the hold; it never stops a task, only the robot.
//  4. The body advances one tick (the simulator its virtual time; a real
//     robot moves on by itself while the pacer waits).
//  5. A new contact of the body halts every task: a collision (the robot
//     moved into a wall, a box, the charger, a target or a person) or a
//     contact while it stood (a person walked into it).
//  6. A protective stop the HAL latched (the drive does not follow, the
//     odometry jumps, a critical battery, the e-stop) halts every task once
//     the running movement has had one control period to fail with the
//     HAL's note; from the moment it latched, the HAL refuses every drive
//     command that does not slow the robot down.
//  7. The observers see the step (trace, plot, progress, the planner link).
// What the tools show of the motion (plans, the running path's reference
// point and deviations) is recorded by the stack's MotionRecorder.
// A halt (1, 5, 6) is protective: nothing resumes by itself, the halted
// tasks stay halted, and while the HAL's stop is latched only
// ResetProtectiveStop() (refused while the e-stop is pressed) lifts it.
// A batch run (ilmr-run, the experiments) ends at the first halt.
#pragma once

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hal/hal.h"
#include "host/body.h"
#include "host/motion_recorder.h"
#include "host/pacer.h"
#include "model/robot_model.h"
#include "runtime/commands/commands.h"
#include "vm/vm.h"

namespace ilmr::host {

// The run ends with the robot at rest: below this speed (m/s) it stands.
inline constexpr double kAtRest = 1e-3;
// How long (s of robot time) a controlled stop at the end of a run may take.
inline constexpr double kMaxSettle = 30.0;

// Why the stack halted every task (rules 1, 5 and 6 of Step()).
enum class HaltCause : uint8_t { None, EStop, Contact, ProtectiveStop };

class RobotStack;

struct StackOptions {
  hal::HalConfig hal;
  // The VM of a live session: its program grows while it runs
  // (VmConfig::live; tools/live's LiveSession feeds it).
  bool live = false;
};

// What a tool watches: called after every step, and after every step of a
// controlled stop (BringToRest).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void OnStep(const RobotStack& stack) = 0;
};

class RobotStack {
 public:
  // `body` outlives the stack; the model is copied.
  RobotStack(Body& body, const RobotModel& model, StackOptions options = {});
  ~RobotStack();
  RobotStack(const RobotStack&) = delete;
  RobotStack& operator=(const RobotStack&) = delete;

  // A whole program to run (the VM keeps a reference: `p` outlives it).
  void Load(const Program& p, Vm::ProgramTrust trust = Vm::ProgramTrust::Unverified);
  // One tick, as the contract above says.
  void Step();
  // A step of the runtime and the body without the VM: BringToRest's, and
  // that of a controller driving the HAL itself (the experiments' trackers).
  void StepWithoutTask();

  HaltCause Halt() const { return halt_; }
  // Lifts a latched protective stop (the HAL's verdict: refused while the
  // e-stop is pressed, or when there is none). Nothing resumes.
  hal::Verdict ResetProtectiveStop();

  void AddObserver(StepObserver* o) { observers_.push_back(o); }
  void RemoveObserver(StepObserver* o);

  Body& GetBody() { return body_; }
  const Body& GetBody() const { return body_; }
  hal::Hal& Hal() { return hal_; }
  const hal::Hal& Hal() const { return hal_; }
  runtime::RuntimeEnv& Env() { return env_; }
  const runtime::RuntimeEnv& Env() const { return env_; }
  Vm& Machine() { return *vm_; }
  const Vm& Machine() const { return *vm_; }
  // The runtime's commands; a test may register its own over one.
  CommandRegistry& Registry() { return registry_; }
  const RobotModel& Model() const { return model_; }
  // What the tools show of the motion: plans, the latest controller step,
  // the largest deviations.
  const MotionRecorder& Motion() const { return motion_; }

  // The body's clock (virtual time in the simulator, the wall clock on a
  // robot) and the time since the stack was made.
  double Now() const { return body_.Backend().Now(); }
  double Elapsed() const { return Now() - start_; }
  double Dt() const { return vm_->Dt(); }
  // The speed the tools see (the truth, else the odometry; 0 before any).
  double Speed() const;
  bool AtRest() const;

 private:
  void HaltAll(HaltCause cause);
  void Notify();

  RobotModel model_;
  Body& body_;
  hal::Hal hal_;
  runtime::RuntimeEnv env_;
  MotionRecorder motion_;
  CommandRegistry registry_;
  std::unique_ptr<Vm> vm_;
  std::vector<StepObserver*> observers_;
  double start_ = 0;
  HaltCause halt_ = HaltCause::None;
  // Rules 1 and 6 halt once per latch of the HAL's stop (or press of the e-stop).
  bool latch_halted_ = false;
  size_t contacts_seen_ = 0;
};

// What an error that left a tick or a stop was (formatting allocates: say
// it only after the robot was stopped).
struct Thrown {
  std::string what;
  bool out_of_memory = false;
};
Thrown Describe(const std::exception_ptr& e);

// How a controlled stop ended.
struct RestResult {
  bool at_rest = false;
  // Why not, or what went wrong on the way (empty when it just stopped).
  std::string note;
};

// The one controlled stop, however a run or a session ends (the task
// completed, failed or was halted, a signal, --max-time, :quit, a silent MCP
// client): the VM no longer ticks; the runtime's stop ramp brings the
// commanded speed to zero within max_accel per control period (a halt is
// never a jump to zero) while the body moves on, until the robot stands
// (|v| < kAtRest) or `max_wait` s of robot time have passed. The steps are
// paced by `pacer` when given and seen by the observers. `cut_short` (a
// second signal) ends the ramp at once. It always ends in the body's
// immediate stop (StopNow: nothing on the simulator, a zero twist on a
// robot), so an error inside the ramp — said in the note, after the robot
// was stopped — never leaves the stop half done.
RestResult BringToRest(RobotStack& stack, Pacer* pacer, double max_wait,
                       const std::function<bool()>& cut_short = {});

}  // namespace ilmr::host
