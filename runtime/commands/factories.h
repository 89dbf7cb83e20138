// How a runtime command is registered: one row, id → factory, in the table
// at the end of the file that implements it (Make<Class> builds a command of
// that class). register.cpp puts the four tables below into the registry
// (RegisterRuntimeCommands); Registry.EachRuntimeCommandOfTheCatalogHasOneRow
// fails when a catalog command has no row or two, or a row no catalog command.
#pragma once

#include <memory>
#include <span>

#include "vm/command.h"

namespace ilmr::runtime {

using Factory = std::unique_ptr<Command> (*)(const CallSite&);

struct CommandRow {
  CommandId id;
  Factory make;
};

// A factory that makes a T from the constants kArgs (`Make<GotoXY, true>`).
template <class T, auto... kArgs>
std::unique_ptr<Command> Make(const CallSite&) {
  return std::make_unique<T>(kArgs...);
}

// The tables, one per file.
std::span<const CommandRow> MovementCommands();    // movement_commands.cpp
std::span<const CommandRow> FollowWallCommands();  // followwall.cpp
std::span<const CommandRow> DefineCommands();      // define_commands.cpp
std::span<const CommandRow> ActionCommands();      // action_commands.cpp

}  // namespace ilmr::runtime
