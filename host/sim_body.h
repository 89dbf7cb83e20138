// The simulator as a RobotStack's body: it owns the sim::Simulator (or a
// test's subclass of it), and one tick advances its virtual time; the state
// the tools show is the ground truth, contacts are its contacts (collisions
// and those while the robot stood).
#pragma once

#include <memory>
#include <vector>

#include "host/body.h"
#include "simulator/simulator.h"
#include "simulator/world.h"

namespace ilmr::host {

class SimBody final : public Body {
 public:
  // `faults` act from the start (Simulator's constructor).
  SimBody(sim::World world, const RobotModel& model, sim::SimConfig config = {},
          std::vector<sim::Fault> faults = {})
      : sim_(std::make_unique<sim::Simulator>(std::move(world), model, config, std::move(faults))) {
  }
  explicit SimBody(std::unique_ptr<sim::Simulator> sim) : sim_(std::move(sim)) {}

  hal::RobotBackend& Backend() override { return *sim_; }
  void Advance(double dt) override { sim_->Advance(dt); }
  bool HasTruth() const override { return true; }
  std::optional<BodyState> State() const override {
    const sim::VehicleState& t = sim_->Truth();
    return BodyState{t.pose, t.speed, t.curvature, t.distance};
  }
  std::optional<hal::Pose> TrueNavPose() const override {
    return sim_->WorldToNav(sim_->TruePose());
  }
  hal::Pose NavToWorld(const hal::Pose& p) const override { return sim_->NavToWorld(p); }
  // Every contact, those while the robot stood too (a person walking into
  // it): the host halts on each new one.
  size_t Contacts() const override { return sim_->ContactCount(); }

  sim::Simulator& Sim() { return *sim_; }
  const sim::Simulator& Sim() const { return *sim_; }

 private:
  std::unique_ptr<sim::Simulator> sim_;
};

}  // namespace ilmr::host
