// The factory of each runtime command, one per file group; register.cpp
// puts them into the registry from one table (RegisterRuntimeCommands).
#pragma once

#include <memory>

#include "vm/command.h"

namespace ilmr::runtime {

using Factory = std::unique_ptr<Command> (*)(const CallSite&);

// movement_commands.cpp
std::unique_ptr<Command> MakeGoahead(const CallSite&);
std::unique_ptr<Command> MakeTurn(const CallSite&);
std::unique_ptr<Command> MakeGotoXY(const CallSite&);
std::unique_ptr<Command> MakeGotoRelXY(const CallSite&);
std::unique_ptr<Command> MakeFollowPath(const CallSite&);
std::unique_ptr<Command> MakeApproach(const CallSite&);
std::unique_ptr<Command> MakeFollowTarget(const CallSite&);
// followwall.cpp
std::unique_ptr<Command> MakeFollowWall(const CallSite&);
// define_commands.cpp
std::unique_ptr<Command> MakeSpeed(const CallSite&);
std::unique_ptr<Command> MakeLocate(const CallSite&);
std::unique_ptr<Command> MakeUse(const CallSite&);
std::unique_ptr<Command> MakeAdvanceStop(const CallSite&);
std::unique_ptr<Command> MakeObsAvoid(const CallSite&);
std::unique_ptr<Command> MakeRecord(const CallSite&);
std::unique_ptr<Command> MakeSavePos(const CallSite&);
std::unique_ptr<Command> MakeCreatePath(const CallSite&);
std::unique_ptr<Command> MakeMoveMode(const CallSite&);
std::unique_ptr<Command> MakeLocMode(const CallSite&);
std::unique_ptr<Command> MakeBodyPose(const CallSite&);
// action_commands.cpp
std::unique_ptr<Command> MakeSensor(const CallSite&);
std::unique_ptr<Command> MakeFindTarget(const CallSite&);
std::unique_ptr<Command> MakeActuator(const CallSite&);
std::unique_ptr<Command> MakeManipulate(const CallSite&);
std::unique_ptr<Command> MakeInit(const CallSite&);

}  // namespace ilmr::runtime
