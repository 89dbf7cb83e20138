// What the files of the scheduler (vm.cpp, vm_fibers.cpp, vm_commands.cpp,
// vm_control.cpp) share and nothing else includes.
#pragma once

#include <cstdint>

#include "vm/vm.h"

namespace ilmr::vm_detail {

// Initial value stack of a fiber; Execute grows it up to limits::kMaxStackDepth.
inline constexpr uint32_t kStackCapacity = 16;

inline bool Alive(const CommandRecord& r) {
  return r.state != CommandState::Ended;
}

}  // namespace ilmr::vm_detail
